// Planar EKF: predict from odometry, Joseph-form gated updates. See ekf.hpp / ekf_model.hpp.
#include "hm/bridge/fusion/ekf.hpp"

#include "ekf_structured.hpp"

#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace hm::fusion {

namespace {

void bump(uint32_t& c) {
  if (c < std::numeric_limits<uint32_t>::max()) ++c;
}

/// P = (P + P^T) / 2 in place, element pair by element pair: the same values as the matrix
/// expression (the diagonal is kept exactly) without its temporaries.
template <typename M>
void symmetrize(M& P) {
  for (Eigen::Index j = 0; j < P.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < P.rows(); ++i) {
      const double v = 0.5 * (P(i, j) + P(j, i));
      P(i, j) = v;
      P(j, i) = v;
    }
  }
}

bool finite_all(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

template <int N, bool D>
BasicEkf<N, D>::BasicEkf(const EkfConfig& config)
    : config_(config), s_(Vec::Zero(kStateSize)), P_(Mat::Identity(kStateSize, kStateSize)) {
  P_(kBias, kBias) = 1e-4;
}

template <int N, bool D>
void BasicEkf<N, D>::reset(double time_s, const Vec& s0, const Mat& P0) {
  t_s_ = time_s;
  s_ = s0;
  s_(kTheta) = wrap_angle_rad(s_(kTheta));
  P_ = 0.5 * (P0 + P0.transpose());
  last_nis_ = 0.0;
  counters_ = {};
}

template <int N, bool D>
Outcome BasicEkf<N, D>::predict(double time_s, double ds_m, double dtheta_rad) {
  const double dt_s = time_s - t_s_;
  if (!finite_all({time_s, ds_m, dtheta_rad}) || !(dt_s > 0.0)) return Outcome::Invalid;
  const OdomIncrement u{ds_m, dtheta_rad, dt_s};
  return propagate(time_s, u, odometry_dtheta_var_rad2(u.ds_m, u.dtheta_rad), 0.0);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::predict_relative(double time_s, double dx_m, double dy_m,
                                         double dtheta_rad) {
  const double dt_s = time_s - t_s_;
  if (!finite_all({time_s, dx_m, dy_m, dtheta_rad}) || !(dt_s > 0.0)) return Outcome::Invalid;
  const OdomIncrement u = relative_increment(dx_m, dy_m, dtheta_rad, dt_s);
  return propagate(time_s, u, odometry_dtheta_var_rad2(u.ds_m, u.dtheta_rad), 0.0);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::predict_gyro(double time_s, double dx_m, double dy_m,
                                     double wheel_dtheta_rad, double gyro_z_rad_s,
                                     double gyro_var_rad2_s2) {
  const double dt_s = time_s - t_s_;
  if (!finite_all({time_s, dx_m, dy_m, wheel_dtheta_rad, gyro_z_rad_s}) || !(dt_s > 0.0) ||
      !(gyro_var_rad2_s2 > 0.0))
    return Outcome::Invalid;
  // The wheels' displacement in the frame of their own mid-interval heading, then turned with
  // the gyro's heading change: dtheta = (gyro - b) dt depends on the bias state.
  OdomIncrement u = relative_increment(dx_m, dy_m, wheel_dtheta_rad, dt_s);
  u.dtheta_rad = (gyro_z_rad_s - s_(kBias)) * dt_s;
  return propagate(time_s, u, gyro_var_rad2_s2 * dt_s * dt_s, -dt_s);
}

template <int N, bool D>
double BasicEkf<N, D>::odometry_dtheta_var_rad2(double ds_m, double dtheta_rad) const {
  return config_.dtheta_var_floor_rad2 + config_.dtheta_var_per_m * std::fabs(ds_m) +
         config_.dtheta_var_per_rad * std::fabs(dtheta_rad);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::propagate(double time_s, const OdomIncrement& u, double dtheta_var_rad2,
                                  double dtheta_dbias_s) {
  const double ads = std::fabs(u.ds_m);
  const double ds_var_m2 =
      config_.ds_var_floor_m2 + config_.ds_var_per_m * ads + config_.ds_scale_var * u.ds_m * u.ds_m;
  if constexpr (D) {
    Mat F;
    InputMat<N> G;
    motion_jacobians<N>(s_, u, F, G);
    // dtheta = (gyro - b) dt: the chain rule adds G's dtheta column, times -dt, to F's bias
    // column.
    if (dtheta_dbias_s != 0.0) F.col(kBias) += G.col(1) * dtheta_dbias_s;
    Eigen::Matrix2d U = Eigen::Matrix2d::Zero();
    U(0, 0) = ds_var_m2;
    U(1, 1) = dtheta_var_rad2;
    s_ = motion_model<N>(s_, u);
    P_ = F * P_ * F.transpose() + G * U * G.transpose();
    P_(kBias, kBias) += config_.gyro_bias_rw_rad2_s3 * u.dt_s;
    symmetrize(P_);
  } else {
    const double mid_rad = s_(kTheta) + 0.5 * u.dtheta_rad;
    const double c = std::cos(mid_rad);
    const double sn = std::sin(mid_rad);
    const double inv_dt = 1.0 / u.dt_s;
    structured_covariance_predict(P_, u, c, sn, dtheta_dbias_s, ds_var_m2, dtheta_var_rad2,
                                  config_.gyro_bias_rw_rad2_s3 * u.dt_s);
    s_(kX) += u.ds_m * c - u.lateral_m * sn;
    s_(kY) += u.ds_m * sn + u.lateral_m * c;
    s_(kTheta) = wrap_angle_rad(s_(kTheta) + u.dtheta_rad);
    s_(kV) = u.ds_m * inv_dt;
    s_(kOmega) = u.dtheta_rad * inv_dt;
  }
  t_s_ = time_s;
  return Outcome::Applied;
}

template <int N, bool D>
Outcome BasicEkf<N, D>::predict_wheels(double time_s, double d_left_m, double d_right_m,
                                       double track_m) {
  if (!(track_m > 0.0)) return Outcome::Invalid;
  return predict(time_s, 0.5 * (d_left_m + d_right_m), (d_right_m - d_left_m) / track_m);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::reset_bias(double bias_rad_s, double var_rad2_s2) {
  if (!std::isfinite(bias_rad_s) || !(var_rad2_s2 > 0.0) || !std::isfinite(var_rad2_s2))
    return Outcome::Invalid;
  s_(kBias) = bias_rad_s;
  for (int i = 0; i < kStateSize; ++i) {
    P_(i, kBias) = 0.0;
    P_(kBias, i) = 0.0;
  }
  P_(kBias, kBias) = var_rad2_s2;
  return Outcome::Applied;
}

template <int N, bool D>
Outcome BasicEkf<N, D>::count(Meas kind, Outcome o) {
  MeasCounters& c = counters_[static_cast<size_t>(kind)];
  switch (o) {
    case Outcome::Applied:
      bump(c.applied);
      break;
    case Outcome::Gated:
      bump(c.gated);
      break;
    case Outcome::Disabled:
      bump(c.disabled);
      break;
    case Outcome::Stale:
      bump(c.stale);
      break;
    case Outcome::Invalid:
      bump(c.invalid);
      break;
  }
  return o;
}

template <int N, bool D>
bool BasicEkf<N, D>::lag_ok(Meas kind, double time_s, double& lag_s) {
  lag_s = t_s_ - time_s;
  if (std::fabs(lag_s) > config_.max_lag_s) {
    count(kind, Outcome::Stale);
    return false;
  }
  return true;
}

template <int N, bool D>
template <int M>
Outcome BasicEkf<N, D>::fuse(Meas kind, const Eigen::Matrix<double, M, 1>& innovation,
                             const Eigen::Matrix<double, M, N>& H,
                             const Eigen::Matrix<double, M, M>& R, double gate_chi2) {
  using MM = Eigen::Matrix<double, M, M>;
  const Eigen::Matrix<double, N, M> PHt = P_ * H.transpose();
  const MM S = H * PHt + R;
  const MM S_inv = S.inverse();
  const double nis = (innovation.transpose() * S_inv * innovation)(0, 0);
  if (!std::isfinite(nis)) return count(kind, Outcome::Invalid);
  last_nis_ = nis;
  if (nis > gate_chi2) return count(kind, Outcome::Gated);
  const Eigen::Matrix<double, N, M> K = PHt * S_inv;
  s_ += K * innovation;
  s_(kTheta) = wrap_angle_rad(s_(kTheta));
  const Mat IKH = Mat::Identity(kStateSize, kStateSize) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  symmetrize(P_);
  return count(kind, Outcome::Applied);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::scalar_update(Meas kind, double innovation, const RowVec<N>& H,
                                      double var) {
  if constexpr (D) {
    constexpr int M = meas_dim<N>(1);
    Eigen::Matrix<double, M, 1> y(1);
    y(0) = innovation;
    Eigen::Matrix<double, M, M> R(1, 1);
    R(0, 0) = var;
    return fuse<M>(kind, y, H, R, config_.gate_chi2_1dof);
  } else {
    // fuse() for one dimension. With b = P H^T and S = H b + R the Joseph form with the optimal
    // gain K = b / S, (I - K H) P (I - K H)^T + K R K^T, is P - b b^T / S: computed so, every
    // element pair (i, j), (j, i) takes the same rounding and P stays exactly symmetric. H has
    // two to four non-zeros: b is gathered from those columns only.
    Vec b = Vec::Zero();
    for (int j = 0; j < kStateSize; ++j) {
      if (H(j) != 0.0) b += H(j) * P_.col(j);
    }
    const double S = H.dot(b) + var;
    const double nis = innovation * innovation / S;
    const double inv_s = 1.0 / S;  // both divisions issued together: they overlap
    if (!std::isfinite(nis)) return count(kind, Outcome::Invalid);
    last_nis_ = nis;
    if (nis > config_.gate_chi2_1dof) return count(kind, Outcome::Gated);
    s_ += b * (innovation * inv_s);
    s_(kTheta) = wrap_angle_rad(s_(kTheta));
    P_.noalias() -= (b * b.transpose()) * inv_s;
    return count(kind, Outcome::Applied);
  }
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_gyro(double time_s, double gyro_z_rad_s, double var_rad2_s2) {
  if (!finite_all({time_s, gyro_z_rad_s}) || !(var_rad2_s2 > 0.0))
    return count(Meas::Gyro, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Gyro, time_s, lag_s)) return Outcome::Stale;
  RowVec<N> H;
  const double h = gyro_model<N>(s_, H);
  return scalar_update(Meas::Gyro, gyro_z_rad_s - h, H, var_rad2_s2);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_mag_heading(double time_s, double heading_rad, double var_rad2) {
  if (!config_.mag_enabled) return count(Meas::Mag, Outcome::Disabled);
  if (!finite_all({time_s, heading_rad}) || !(var_rad2 > 0.0))
    return count(Meas::Mag, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Mag, time_s, lag_s)) return Outcome::Stale;
  RowVec<N> H;
  const double h = heading_model<N>(s_, lag_s, H);
  return scalar_update(Meas::Mag, wrap_angle_rad(heading_rad - h), H, var_rad2);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_heading(double time_s, double heading_rad, double var_rad2) {
  if (!finite_all({time_s, heading_rad}) || !(var_rad2 > 0.0))
    return count(Meas::Heading, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Heading, time_s, lag_s)) return Outcome::Stale;
  RowVec<N> H;
  const double h = heading_model<N>(s_, lag_s, H);
  return scalar_update(Meas::Heading, wrap_angle_rad(heading_rad - h), H, var_rad2);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_landmark(double time_s, Axis axis, double coordinate_m,
                                        double offset_x_m, double offset_y_m, double var_m2) {
  if (!finite_all({time_s, coordinate_m, offset_x_m, offset_y_m}) || !(var_m2 > 0.0))
    return count(Meas::Landmark, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Landmark, time_s, lag_s)) return Outcome::Stale;
  RowVec<N> H;
  const double h = landmark_model<N>(s_, axis, offset_x_m, offset_y_m, lag_s, H);
  return scalar_update(Meas::Landmark, coordinate_m - h, H, var_m2);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_pose(double time_s, double x_m, double y_m, double theta_rad,
                                    double var_x_m2, double var_y_m2, double var_theta_rad2) {
  if (!finite_all({time_s, x_m, y_m, theta_rad}) || !(var_x_m2 > 0.0) || !(var_y_m2 > 0.0) ||
      !(var_theta_rad2 > 0.0))
    return count(Meas::Pose, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Pose, time_s, lag_s)) return Outcome::Stale;
  constexpr int M = meas_dim<N>(3);
  PoseJac<N> H;
  const PoseVec<N> h = pose_model<N>(s_, lag_s, H);
  Eigen::Matrix<double, M, 1> y(3);
  y << x_m - h(0), y_m - h(1), wrap_angle_rad(theta_rad - h(2));
  Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero(3, 3);
  R(0, 0) = var_x_m2;
  R(1, 1) = var_y_m2;
  R(2, 2) = var_theta_rad2;
  return fuse<M>(Meas::Pose, y, H, R, config_.gate_chi2_3dof);
}

template <int N, bool D>
Outcome BasicEkf<N, D>::update_pose_cov(double time_s, double x_m, double y_m, double theta_rad,
                                        const Eigen::Matrix3d& cov, double gate_chi2) {
  if (!finite_all({time_s, x_m, y_m, theta_rad}) || !cov.allFinite() || !(cov(0, 0) > 0.0) ||
      !(cov(1, 1) > 0.0) || !(cov(2, 2) > 0.0) || !(cov.determinant() > 0.0))
    return count(Meas::Pose, Outcome::Invalid);
  double lag_s = 0.0;
  if (!lag_ok(Meas::Pose, time_s, lag_s)) return Outcome::Stale;
  constexpr int M = meas_dim<N>(3);
  PoseJac<N> H;
  const PoseVec<N> h = pose_model<N>(s_, lag_s, H);
  Eigen::Matrix<double, M, 1> y(3);
  y << x_m - h(0), y_m - h(1), wrap_angle_rad(theta_rad - h(2));
  Eigen::Matrix<double, M, M> R(3, 3);
  R = 0.5 * (cov + cov.transpose());
  return fuse<M>(Meas::Pose, y, H, R, gate_chi2);
}

double mag_heading_rad(double mag_x, double mag_y, double north_rad) {
  if (mag_x == 0.0 && mag_y == 0.0) return std::numeric_limits<double>::quiet_NaN();
  // North appears in the body frame at angle atan2(mag_y, mag_x) = north_rad - theta.
  return wrap_angle_rad(north_rad - std::atan2(mag_y, mag_x));
}

template class BasicEkf<kStateSize>;
template class BasicEkf<kStateSize, true>;
template class BasicEkf<Eigen::Dynamic>;

}  // namespace hm::fusion
