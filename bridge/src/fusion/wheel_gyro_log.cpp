#include "hm/bridge/fusion/wheel_gyro_log.hpp"

namespace hm::fusion {

WheelGyroFusion fuse_wheel_gyro(const std::vector<WheelGyroRow>& rows,
                                const OdometryFusionConfig& cfg) {
  WheelGyroFusion out;
  OdometryFusion f(cfg);
  // Rows that stand (counts unchanged) are gathered three at a time into one odometry interval:
  // the filter's rest test needs three gyro samples in an interval to see the bias in them.
  constexpr int kRestSamples = 3;
  int pending = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const WheelGyroRow& r = rows[k];
    if (k > 0) {
      ImuSample s;
      s.time_s = r.t_s;
      s.gyro_z_rad_s = r.gyro_z_rad_s;
      f.push_imu(s);
      ++pending;
    }
    const bool standing = r.has_counts && k > 0 &&
                          r.enc_left_counts == rows[k - 1].enc_left_counts &&
                          r.enc_right_counts == rows[k - 1].enc_right_counts;
    if (k == 0 || !standing || pending >= kRestSamples || k + 1 == rows.size()) {
      WheelReport w;  // the filter only compares counts for equality: int32 wrap is harmless
      w.enc_left_counts = static_cast<int32_t>(r.enc_left_counts);
      w.enc_right_counts = static_cast<int32_t>(r.enc_right_counts);
      w.motors_off = standing;
      f.on_odometry(r.t_s, r.odometry, w);
      pending = 0;
    }
    out.poses.push_back(f.pose());
  }
  out.gyro_samples = f.imu_samples();
  out.rest_intervals = f.rest_intervals();
  out.gyro_gated = f.gyro_gated_intervals();
  if (f.started()) out.gyro_bias_rad_s = f.ekf().state()(5);
  return out;
}

}  // namespace hm::fusion
