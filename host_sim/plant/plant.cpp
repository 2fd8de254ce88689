// The plant shared by the firmware targets (see plant.hpp).
#include "hm/sim/plant.hpp"

#include <algorithm>
#include <cmath>

namespace hm::sim {
namespace {

uint64_t period_us(double rate_hz) {
  return static_cast<uint64_t>(std::llround(1e6 / std::max(1.0, rate_hz)));
}

}  // namespace

uint16_t adc_10bit(uint16_t v, uint16_t adc_max) {
  if (adc_max == 0) return 0;
  const uint32_t s = (static_cast<uint32_t>(v) * 1023u + adc_max / 2u) / adc_max;
  return static_cast<uint16_t>(std::min<uint32_t>(s, 1023u));
}

Plant::Plant(const World& world, const RobotConfig& robot, const Pose2& start_world, uint64_t seed)
    : world_(world),
      robot_(std::make_unique<SimRobot>(robot, world, start_world, seed)),
      frame_{start_world} {}

void Plant::drive(const DriveCommand& cmd, uint32_t dt_us) {
  SimRobot& rb = *robot_;
  rb.body.set_duty(cmd.left_duty, cmd.right_duty);
  if (rb.config.has_servo) rb.servo.set_target_rad(cmd.servo_rad);
  rb.step(dt_us);
}

SonarReading Plant::fire_sonar(uint8_t index, uint64_t t_us) {
  SimRobot& rb = *robot_;
  const double servo = rb.config.has_servo ? rb.servo.angle_rad() : 0.0;
  return rb.sonars.fire(index, t_us, world_, rb.body.pose(), servo);
}

bool Plant::sample_floor(uint64_t now_us, FloorAdc& out) {
  SimRobot& rb = *robot_;
  if ((rb.lights.empty() && rb.grounds.empty()) || now_us < next_adc_us_) return false;
  next_adc_us_ = now_us + kFloorAdcPeriodUs;
  out = FloorAdc{};
  const Pose2 pose = rb.body.pose();
  if (rb.lights.size() >= 1)
    out.counts[0] = adc_10bit(rb.lights[0].read(world_, pose), rb.config.light.adc_max);
  if (rb.lights.size() >= 2)
    out.counts[1] = adc_10bit(rb.lights[1].read(world_, pose), rb.config.light.adc_max);
  if (!rb.grounds.empty())
    out.counts[2] = adc_10bit(rb.grounds[0].read(world_, pose), rb.config.ground.adc_max);
  return true;
}

bool Plant::sample_imu(uint64_t now_us, ImuRecord& out) {
  SimRobot& rb = *robot_;
  if (!rb.imu || now_us < next_gyro_us_) return false;
  Imu& imu = *rb.imu;
  const ImuConfig& c = imu.config();
  next_gyro_us_ = now_us + period_us(c.gyro_rate_hz);
  const ImuTruth truth = rb.truth();
  out = ImuRecord{};
  out.t_us = now_us;
  out.gyro_z_rad_s = imu.gyro_z_rad_s(now_us, truth);
  const Vec3 a = imu.accel_m_s2(truth);
  out.accel_x_m_s2 = a.x;
  out.accel_y_m_s2 = a.y;
  if (now_us >= next_mag_us_) {
    next_mag_us_ = now_us + period_us(c.mag_rate_hz);
    const Vec3 m = imu.mag_ut(truth);
    out.has_mag = true;
    out.mag_x_ut = m.x;
    out.mag_y_ut = m.y;
  }
  return true;
}

}  // namespace hm::sim

// Rationale
// - The floor sensors are sampled only on robots that have them, at the firmware's sense-task
//   period; the IMU at its configured rates (the magnetometer slower). A target that records its
//   inputs (the native runner's sensors.csv) records exactly what these return, so a replay needs
//   no plant at all.
// - The frame conversion is hm::geo's relative/compose with the start pose: the firmware's odometry
//   starts at (0, 0, 0) facing along the start heading.
