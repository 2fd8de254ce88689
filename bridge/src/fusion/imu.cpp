// IMU helpers and the simulated source.
#include "hm/bridge/fusion/imu.hpp"

#include "hm/bridge/fusion/ekf_model.hpp"

#include <cmath>

namespace hm::fusion {

ImuMount ImuMount::from_ypr(double yaw_rad, double pitch_rad, double roll_rad) {
  ImuMount m;
  m.base_from_imu = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  return m;
}

double yaw_rad(const Eigen::Quaterniond& world_from_base) {
  const Eigen::Vector3d f = world_from_base * Eigen::Vector3d::UnitX();
  return wrap_angle_rad(std::atan2(f.y(), f.x()));
}

double horizontal_fraction(const Eigen::Quaterniond& world_from_base) {
  const Eigen::Vector3d f = world_from_base.normalized() * Eigen::Vector3d::UnitX();
  return std::hypot(f.x(), f.y());
}

Status SimulatedImu::next(ImuSample& out) {
  if (queue_.empty()) return Status::Empty;
  out = queue_.front();
  queue_.pop_front();
  return Status::Ok;
}

}  // namespace hm::fusion
