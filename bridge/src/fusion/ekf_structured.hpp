/// @file
/// Internal to the EKF: the structured covariance predict of BasicEkf<6> (see ekf.cpp).
#pragma once

#include "hm/bridge/fusion/ekf_model.hpp"

namespace hm::fusion {

using Mat6 = StateMat<kStateSize>;

/// P' = F P F^T + G U G^T + Q for the motion model's Jacobians at the mid-interval heading with
/// cosine c and sine sn, U = diag(ds_var_m2, dtheta_var_rad2), Q the bias random walk's
/// bias_rw_var_rad2_s2 on the bias; dtheta_dbias_s is d(dtheta)/d(bias) (-dt with the gyro as the
/// heading input, else 0). P must be exactly symmetric; it stays so. The same values to the bit as
/// the dense product F * P * F^T + G * U * G^T evaluated term by term.
void structured_covariance_predict(Mat6& P, const OdomIncrement& u, double c, double sn,
                                   double dtheta_dbias_s, double ds_var_m2, double dtheta_var_rad2,
                                   double bias_rw_var_rad2_s2);

}  // namespace hm::fusion
