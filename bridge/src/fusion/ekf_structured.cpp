/// @file
/// The 6-state EKF's covariance predict with the motion Jacobians' structure written out
/// (ekf_structured.hpp; used by ekf.cpp's production filter).
#include "ekf_structured.hpp"

namespace hm::fusion {

namespace {

/// Copies the lower triangle of the 6 x 6 P onto the upper one, unrolled.
void mirror_lower(Mat6& P) {
  P(0, 1) = P(1, 0);
  P(0, 2) = P(2, 0);
  P(0, 3) = P(3, 0);
  P(0, 4) = P(4, 0);
  P(0, 5) = P(5, 0);
  P(1, 2) = P(2, 1);
  P(1, 3) = P(3, 1);
  P(1, 4) = P(4, 1);
  P(1, 5) = P(5, 1);
  P(2, 3) = P(3, 2);
  P(2, 4) = P(4, 2);
  P(2, 5) = P(5, 2);
  P(3, 4) = P(4, 3);
  P(3, 5) = P(5, 3);
  P(4, 5) = P(5, 4);
}

}  // namespace

void structured_covariance_predict(Mat6& P, const OdomIncrement& u, double c, double sn,
                                   double dtheta_dbias_s, double ds_var_m2, double dtheta_var_rad2,
                                   double bias_rw_var_rad2_s2) {
  // The same F P F^T + G U G^T with F's structure spelled out, term by term in the dense
  // product's order (so the result is the same to the bit). F = I except F(x, theta) = a,
  // F(y, theta) = b, the bias column (0.5 a d, 0.5 b d, d, -, d / dt, 1) when the gyro is the
  // heading input (d = -dt, else 0) and zero v, omega rows. P is symmetric, so the rows of F P
  // are the columns P F^T: qx = F_x P, qy = F_y P, qt = F_theta P; F_omega P = (d / dt) P_b,
  // F_b P = P_b. Then P'(i, j) = F_j . (F_i P) for the lower triangle, mirrored at the end;
  // G U G^T adds two rank-1 terms over the non-zeros of G's columns (U is diagonal).
  const double a = -u.ds_m * sn - u.lateral_m * c;  // F(x, theta)
  const double b = u.ds_m * c - u.lateral_m * sn;   // F(y, theta)
  const double inv_dt = 1.0 / u.dt_s;
  const double d = dtheta_dbias_s;  // F(theta, bias) = G(theta, dtheta) * d
  const double ea = 0.5 * a * d;    // F(x, bias)
  const double eb = 0.5 * b * d;    // F(y, bias)
  const double dw = inv_dt * d;     // F(omega, bias)
  using V6 = Eigen::Matrix<double, kStateSize, 1>;
  const V6 pb = P.col(kBias);
  const V6 qx = (P.col(kX) + a * P.col(kTheta)) + ea * pb;
  const V6 qy = (P.col(kY) + b * P.col(kTheta)) + eb * pb;
  const V6 qt = P.col(kTheta) + d * pb;
  const V6 qw = 0.0 + dw * pb.array();  // F_omega P, as the dense loop builds it
  const auto fx = [&](const V6& q) { return ((0.0 + q(kX)) + q(kTheta) * a) + q(kBias) * ea; };
  const auto fy = [&](const V6& q) { return ((0.0 + q(kY)) + q(kTheta) * b) + q(kBias) * eb; };
  const auto ft = [&](const V6& q) { return (0.0 + q(kTheta)) + q(kBias) * d; };
  const auto fw = [&](const V6& q) { return 0.0 + q(kBias) * dw; };
  // Column j holds F_j . (F_i P) for the rows i >= j; F_v = 0 gives zeros.
  P(kX, kX) = fx(qx);
  P(kY, kX) = fx(qy);
  P(kTheta, kX) = fx(qt);
  P(kV, kX) = 0.0;
  P(kOmega, kX) = fx(qw);
  P(kBias, kX) = fx(pb);
  P(kY, kY) = fy(qy);
  P(kTheta, kY) = fy(qt);
  P(kV, kY) = 0.0;
  P(kOmega, kY) = fy(qw);
  P(kBias, kY) = fy(pb);
  P(kTheta, kTheta) = ft(qt);
  P(kV, kTheta) = 0.0;
  P(kOmega, kTheta) = ft(qw);
  P(kBias, kTheta) = ft(pb);
  P(kV, kV) = 0.0;
  P(kOmega, kV) = 0.0;
  P(kBias, kV) = 0.0;
  P(kOmega, kOmega) = fw(qw);
  P(kBias, kOmega) = fw(pb);
  P(kBias, kBias) = 0.0 + pb(kBias);
  // G U G^T: column ds (x, y, v) = (c, sn, 1 / dt), column dtheta (x, y, theta, omega) =
  // (a / 2, b / 2, 1, 1 / dt); the lower triangle of each rank-1 term.
  const double ha = 0.5 * a;
  const double hb = 0.5 * b;
  P(kX, kX) += ds_var_m2 * (c * c);
  P(kY, kX) += ds_var_m2 * (sn * c);
  P(kY, kY) += ds_var_m2 * (sn * sn);
  P(kV, kX) += ds_var_m2 * (inv_dt * c);
  P(kV, kY) += ds_var_m2 * (inv_dt * sn);
  P(kV, kV) += ds_var_m2 * (inv_dt * inv_dt);
  P(kX, kX) += dtheta_var_rad2 * (ha * ha);
  P(kY, kX) += dtheta_var_rad2 * (hb * ha);
  P(kY, kY) += dtheta_var_rad2 * (hb * hb);
  P(kTheta, kX) += dtheta_var_rad2 * (1.0 * ha);
  P(kTheta, kY) += dtheta_var_rad2 * (1.0 * hb);
  P(kTheta, kTheta) += dtheta_var_rad2 * (1.0 * 1.0);
  P(kOmega, kX) += dtheta_var_rad2 * (inv_dt * ha);
  P(kOmega, kY) += dtheta_var_rad2 * (inv_dt * hb);
  P(kOmega, kTheta) += dtheta_var_rad2 * (inv_dt * 1.0);
  P(kOmega, kOmega) += dtheta_var_rad2 * (inv_dt * inv_dt);
  P(kBias, kBias) += bias_rw_var_rad2_s2;
  mirror_lower(P);
}

}  // namespace hm::fusion
