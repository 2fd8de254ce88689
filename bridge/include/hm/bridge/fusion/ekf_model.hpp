/// @file
/// Planar EKF models: the odometry motion model and the measurement models, each with its
/// analytic Jacobian. Templated on the state dimension N so that the fixed-size filter (N = 6)
/// and the dynamic-size benchmark baseline (N = Eigen::Dynamic, runtime size 6) run the very same
/// math. Derivations at the end of this file.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::fusion {

/// Position of each component in the state vector [x_m, y_m, theta_rad, v_m_s, omega_rad_s,
/// gyro_bias_rad_s]. x, y in the map frame; theta counter-clockwise from the map x axis.
enum StateIndex : int { kX = 0, kY = 1, kTheta = 2, kV = 3, kOmega = 4, kBias = 5 };
constexpr int kStateSize = 6;  ///< runtime dimension of every state vector

template <int N>
using StateVec = Eigen::Matrix<double, N, 1>;
template <int N>
using StateMat = Eigen::Matrix<double, N, N>;
template <int N>
using InputMat = Eigen::Matrix<double, N, 2>;  ///< d(state)/d(odometry input)
template <int N>
using RowVec = Eigen::Matrix<double, 1, N>;  ///< Jacobian of a scalar measurement
/// Dimension m of a measurement for a filter of dimension N (Dynamic stays Dynamic).
template <int N>
constexpr int meas_dim(int m) {
  return N == Eigen::Dynamic ? Eigen::Dynamic : m;
}
template <int N>
using PoseVec = Eigen::Matrix<double, meas_dim<N>(3), 1>;
template <int N>
using PoseJac = Eigen::Matrix<double, meas_dim<N>(3), N>;

/// The filter's name for geo::wrap_rad: wraps an angle (rad) into [-pi, pi).
inline double wrap_angle_rad(double a_rad) {
  return geo::wrap_rad(a_rad);
}

/// Odometry increment over one encoder interval: the control input of the predict step. The
/// displacement is given in the frame of the mid-interval heading theta + dtheta / 2: ds_m along
/// it, lateral_m across it (left positive). A constant-curvature arc has lateral_m = 0; the
/// relative pose of two odometry poses generally does not (see relative_increment()).
struct OdomIncrement {
  double ds_m = 0.0;        ///< displacement along the mid-interval heading, m (signed)
  double dtheta_rad = 0.0;  ///< heading change according to the wheels, rad (signed)
  double dt_s = 0.0;        ///< interval length, s (> 0)
  double lateral_m = 0.0;   ///< displacement across the mid-interval heading, m (left positive)
};

/// The increment that moves a pose exactly by the relative pose (dx_m forward, dy_m left, in the
/// frame at the start of the interval; heading change dtheta_rad) over dt_s: composing the
/// result with motion_model reproduces pose (+) relative for any dtheta_rad.
inline OdomIncrement relative_increment(double dx_m, double dy_m, double dtheta_rad, double dt_s) {
  const double c = std::cos(0.5 * dtheta_rad);
  const double s = std::sin(0.5 * dtheta_rad);
  return OdomIncrement{c * dx_m + s * dy_m, dtheta_rad, dt_s, -s * dx_m + c * dy_m};
}

/// Axis of a landmark whose world coordinate is known (a tape line x = c or y = c).
enum class Axis : uint8_t { X = 0, Y = 1 };

/// Motion model f(s, u): integrates the increment at the mid-interval heading and sets v and
/// omega to the interval's average rates. s: state (theta any value); u.dt_s > 0.
/// Returns the predicted state with theta wrapped into [-pi, pi).
template <int N>
StateVec<N> motion_model(const StateVec<N>& s, const OdomIncrement& u) {
  const double mid_rad = s(kTheta) + 0.5 * u.dtheta_rad;
  const double c = std::cos(mid_rad);
  const double sn = std::sin(mid_rad);
  StateVec<N> out = s;
  out(kX) = s(kX) + u.ds_m * c - u.lateral_m * sn;
  out(kY) = s(kY) + u.ds_m * sn + u.lateral_m * c;
  out(kTheta) = wrap_angle_rad(s(kTheta) + u.dtheta_rad);
  out(kV) = u.ds_m / u.dt_s;
  out(kOmega) = u.dtheta_rad / u.dt_s;
  return out;
}

/// Jacobians of motion_model: F = df/ds (N x N), G = df/du (N x 2, columns ds_m, dtheta_rad).
/// Same domain as motion_model; F and G are resized for the dynamic variant.
template <int N>
void motion_jacobians(const StateVec<N>& s, const OdomIncrement& u, StateMat<N>& F,
                      InputMat<N>& G) {
  const double mid_rad = s(kTheta) + 0.5 * u.dtheta_rad;
  const double c = std::cos(mid_rad);
  const double sn = std::sin(mid_rad);
  const double dx_dtheta = -u.ds_m * sn - u.lateral_m * c;  // d(x')/d(theta)
  const double dy_dtheta = u.ds_m * c - u.lateral_m * sn;   // d(y')/d(theta)
  F = StateMat<N>::Identity(kStateSize, kStateSize);
  F(kX, kTheta) = dx_dtheta;
  F(kY, kTheta) = dy_dtheta;
  F(kV, kV) = 0.0;
  F(kOmega, kOmega) = 0.0;
  G = InputMat<N>::Zero(kStateSize, 2);
  G(kX, 0) = c;
  G(kY, 0) = sn;
  G(kV, 0) = 1.0 / u.dt_s;
  G(kX, 1) = 0.5 * dx_dtheta;
  G(kY, 1) = 0.5 * dy_dtheta;
  G(kTheta, 1) = 1.0;
  G(kOmega, 1) = 1.0 / u.dt_s;
}

/// Gyro z model: h = omega + gyro_bias (rad/s). Fills H (1 x N). Returns the predicted reading.
template <int N>
double gyro_model(const StateVec<N>& s, RowVec<N>& H) {
  H = RowVec<N>::Zero(1, kStateSize);
  H(0, kOmega) = 1.0;
  H(0, kBias) = 1.0;
  return s(kOmega) + s(kBias);
}

/// Absolute heading model (magnetometer, AHRS yaw): h = wrap(theta - omega * lag_s), the heading
/// at the measurement time, lag_s = state time - measurement time (s, either sign, small).
/// Fills H (1 x N). Returns the predicted heading in [-pi, pi).
template <int N>
double heading_model(const StateVec<N>& s, double lag_s, RowVec<N>& H) {
  H = RowVec<N>::Zero(1, kStateSize);
  H(0, kTheta) = 1.0;
  H(0, kOmega) = -lag_s;
  return wrap_angle_rad(s(kTheta) - s(kOmega) * lag_s);
}

/// Landmark model: the world coordinate (axis X or Y, m) of a sensor mounted at body offset
/// (offset_x_m forward, offset_y_m left) at the measurement time lag_s before the state time.
/// Fills H (1 x N). Returns the predicted coordinate, m.
template <int N>
double landmark_model(const StateVec<N>& s, Axis axis, double offset_x_m, double offset_y_m,
                      double lag_s, RowVec<N>& H) {
  const double c = std::cos(s(kTheta));
  const double sn = std::sin(s(kTheta));
  const double tm = s(kTheta) - s(kOmega) * lag_s;
  const double cm = std::cos(tm);
  const double sm = std::sin(tm);
  const double vl = s(kV) * lag_s;
  H = RowVec<N>::Zero(1, kStateSize);
  if (axis == Axis::X) {
    const double dterm = -offset_x_m * sm - offset_y_m * cm;  // d(offset_x_world)/d(tm)
    H(0, kX) = 1.0;
    H(0, kTheta) = vl * sn + dterm;
    H(0, kV) = -lag_s * c;
    H(0, kOmega) = -lag_s * dterm;
    return s(kX) - vl * c + offset_x_m * cm - offset_y_m * sm;
  }
  const double dterm = offset_x_m * cm - offset_y_m * sm;  // d(offset_y_world)/d(tm)
  H(0, kY) = 1.0;
  H(0, kTheta) = -vl * c + dterm;
  H(0, kV) = -lag_s * sn;
  H(0, kOmega) = -lag_s * dterm;
  return s(kY) - vl * sn + offset_x_m * sm + offset_y_m * cm;
}

/// Absolute pose model (GPS-like position plus heading): h = pose at the measurement time,
/// [x_m, y_m, theta_rad] retrodicted by lag_s. Fills H (3 x N). Returns h, heading wrapped.
template <int N>
PoseVec<N> pose_model(const StateVec<N>& s, double lag_s, PoseJac<N>& H) {
  const double c = std::cos(s(kTheta));
  const double sn = std::sin(s(kTheta));
  const double vl = s(kV) * lag_s;
  H = PoseJac<N>::Zero(3, kStateSize);
  H(0, kX) = 1.0;
  H(0, kTheta) = vl * sn;
  H(0, kV) = -lag_s * c;
  H(1, kY) = 1.0;
  H(1, kTheta) = -vl * c;
  H(1, kV) = -lag_s * sn;
  H(2, kTheta) = 1.0;
  H(2, kOmega) = -lag_s;
  PoseVec<N> h(3);
  h << s(kX) - vl * c, s(kY) - vl * sn, wrap_angle_rad(s(kTheta) - s(kOmega) * lag_s);
  return h;
}

}  // namespace hm::fusion

// Derivation (written once).
//
// State s = [x, y, theta, v, omega, b]. The predict step takes the encoder increment
// u = [ds, dtheta] over dt as a control input, integrated at the mid-interval heading
// phi = theta + dtheta/2 (exact for a constant-curvature arc to second order), plus the
// displacement l across phi (zero for an arc; the exact relative pose of two odometry poses):
//   x' = x + ds cos(phi) - l sin(phi),  y' = y + ds sin(phi) + l cos(phi),  theta' = theta +
//   dtheta, v' = ds/dt,  omega' = dtheta/dt,  b' = b.
// relative_increment: a relative pose (dx, dy, dtheta) in the start frame is the displacement
// R(theta) (dx, dy); in the frame of phi it is R(-dtheta/2) (dx, dy) = (ds, l), so
// x' = x + R(phi) (ds, l) = x + R(theta) (dx, dy) exactly. l is data, not a noise input: the noise
// of dtheta turns (ds, l) about phi (d(phi)/d(dtheta) = 1/2), the noise of ds stretches it.
// v and omega are the interval's average rates: they carry no memory of the previous interval
// (rows of F are zero on the diagonal), so all their uncertainty comes from the input noise
// U = diag(var_ds, var_dtheta) through G. Because the same dtheta noise enters theta' and
// omega', P holds cov(theta', omega') = var_dtheta/dt: a gyro reading that corrects omega also
// corrects theta by dt times the rate innovation, i.e. it replaces the wheel heading increment
// by the gyro's one in proportion to their variances. That is how the gyro steers heading.
//   F = df/ds = I except F(x,theta) = -ds sin(phi) - l cos(phi), F(y,theta) = ds cos(phi) - l
//   sin(phi), F(v,v) = F(w,w) = 0. G = df/du: d/dds = [cos(phi), sin(phi), 0, 1/dt, 0, 0]^T,
//              d/ddtheta = [F(x,theta)/2, F(y,theta)/2, 1, 0, 1/dt, 0]^T
//   (phi depends on dtheta with d(phi)/d(dtheta) = 1/2).
//   P' = F P F^T + G U G^T + Q,  Q = diag(0,0,0,0,0, q_b dt) (bias random walk).
//
// Measurements at time t_m are fused at the state time t with lag = t - t_m, retrodicting to
// first order with the interval rates: theta_m = theta - omega lag,
// p_m = p - v lag [cos(theta), sin(theta)].
//   gyro:     h = omega + b                         H = [0 0 0 0 1 1]
//   heading:  h = theta - omega lag                 H = [0 0 1 0 -lag 0]
//   landmark: h = p_m,axis + (R(theta_m) o)_axis for the sensor offset o = (ox, oy):
//     X: h = x - v lag cos(theta) + ox cos(theta_m) - oy sin(theta_m)
//        dh/dtheta = v lag sin(theta) + D,  dh/dv = -lag cos(theta),  dh/domega = -lag D,
//        with D = -ox sin(theta_m) - oy cos(theta_m) (chain rule d(theta_m)/d(omega) = -lag)
//     Y: h = y - v lag sin(theta) + ox sin(theta_m) + oy cos(theta_m)
//        dh/dtheta = -v lag cos(theta) + D', dh/dv = -lag sin(theta), dh/domega = -lag D',
//        with D' = ox cos(theta_m) - oy sin(theta_m)
//   pose:     h = [p_m, theta_m], rows as above with o = 0.
// Angles: theta is wrapped after every step and every heading innovation is wrapped before use.
