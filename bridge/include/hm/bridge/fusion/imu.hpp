/// @file
/// IMU sources behind one small interface: simulated (fed by the caller or host_sim), replayed
/// from CSV (replay.hpp) and a real MPU-9250 on Linux I2C. Samples are in base_link
/// (x forward, y left, z up): each source applies its mounting rotation.
#pragma once

#include "hm/status.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>

namespace hm::fusion {

/// One IMU reading in base_link. Optional parts carry a has_ flag; a variance of 0 means
/// "not given by the source" (the caller then uses its own tuning).
struct ImuSample {
  double time_s = 0.0;            ///< sample time, s (the source's clock or the log's stamp)
  double gyro_z_rad_s = 0.0;      ///< yaw rate, counter-clockwise positive, bias included
  double accel_x_m_s2 = 0.0;      ///< specific force forward, m/s^2
  double accel_y_m_s2 = 0.0;      ///< specific force left, m/s^2
  double gyro_var_rad2_s2 = 0.0;  ///< noise variance of gyro_z, (rad/s)^2; 0 = unknown
  bool has_mag = false;
  double mag_x_ut = 0.0;         ///< magnetic field forward, uT
  double mag_y_ut = 0.0;         ///< magnetic field left, uT
  bool has_orientation = false;  ///< an on-board AHRS attitude is available
  Eigen::Quaterniond orientation_world_base = Eigen::Quaterniond::Identity();
  double heading_var_rad2 = 0.0;  ///< variance of the AHRS yaw, rad^2; 0 = unknown
};

/// Mounting of the IMU chip on the robot: rotation taking chip-frame vectors into base_link.
struct ImuMount {
  Eigen::Matrix3d base_from_imu = Eigen::Matrix3d::Identity();

  /// Mount from the ROS static transform base_link -> imu_link given as yaw, pitch, roll (rad):
  /// base_from_imu = Rz(yaw) Ry(pitch) Rx(roll).
  static ImuMount from_ypr(double yaw_rad, double pitch_rad, double roll_rad);
};

/// Yaw (rad, [-pi, pi)) of base_link's x axis projected on the world's horizontal plane.
double yaw_rad(const Eigen::Quaterniond& world_from_base);

/// Length (0..1) of base_link's x axis projected on the horizontal plane: cos(pitch). Multiply a
/// body-forward distance by it to get the planar distance on a slope.
double horizontal_fraction(const Eigen::Quaterniond& world_from_base);

/// A stream of IMU samples. next() never blocks longer than one bus transaction.
class ImuSource {
 public:
  virtual ~ImuSource() = default;
  /// Fills out with the next sample. Returns Ok, Empty (none available now / end of log), or a
  /// failure status with last_error() describing it.
  virtual Status next(ImuSample& out) = 0;
  /// Human-readable description of the last failure ("" when none).
  virtual const std::string& last_error() const = 0;
};

/// Simulated IMU: the caller (host_sim, a test) pushes samples, the consumer pulls them in
/// order. Unbounded FIFO (bridge side, heap allowed).
class SimulatedImu final : public ImuSource {
 public:
  /// Queues one sample (any content; time_s should not decrease).
  void push(const ImuSample& sample) { queue_.push_back(sample); }
  /// Returns Ok with the oldest sample, or Empty.
  Status next(ImuSample& out) override;
  const std::string& last_error() const override { return error_; }
  size_t pending() const { return queue_.size(); }  ///< samples queued

 private:
  std::deque<ImuSample> queue_;
  std::string error_;
};

/// MPU-9250 settings.
struct Mpu9250Config {
  std::string device = "/dev/i2c-1";  ///< Linux I2C adapter node (Raspberry Pi: bus 1)
  uint8_t address = 0x68;             ///< 0x68 (AD0 low) or 0x69
  int gyro_range_dps = 500;           ///< 250, 500, 1000 or 2000
  int accel_range_g = 4;              ///< 2, 4, 8 or 16
  uint8_t dlpf_cfg = 3;               ///< CONFIG register DLPF_CFG (3 = 41 Hz gyro bandwidth)
  bool enable_mag = true;             ///< read the AK8963 through the bypass multiplexer
  ImuMount mount;                     ///< chip (accel/gyro axes) to base_link
};

/// Accelerometer, gyro and temperature of one 14-byte burst from ACCEL_XOUT_H (0x3B), scaled.
struct Mpu9250Reading {
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  ///< chip frame
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  ///< chip frame
  double temp_c = 0.0;
};

/// Decodes a 14-byte big-endian burst (accel xyz, temperature, gyro xyz) for the given full-scale
/// ranges (accel_range_g in {2,4,8,16}, gyro_range_dps in {250,500,1000,2000}).
Mpu9250Reading mpu9250_decode(const uint8_t burst[14], int accel_range_g, int gyro_range_dps);

/// Real MPU-9250 (or MPU-9255) over /dev/i2c-N: open() checks WHO_AM_I (0x71 / 0x73), wakes the
/// chip, sets ranges and filter; next() reads one burst (and the magnetometer when ready) and
/// stamps it with the clock (CLOCK_MONOTONIC unless set_clock()).
class Mpu9250I2c final : public ImuSource {
 public:
  Mpu9250I2c();
  ~Mpu9250I2c() override;
  Mpu9250I2c(const Mpu9250I2c&) = delete;
  Mpu9250I2c& operator=(const Mpu9250I2c&) = delete;

  /// Opens and configures the chip. Returns Ok; Invalid when the device node cannot be opened
  /// or addressed, or a range is unsupported (last_error() names the device path and the errno
  /// text); Mismatch when WHO_AM_I is not 0x71/0x73; Timeout when a register access fails.
  Status open(const Mpu9250Config& config);
  /// Reads one sample now. Returns Ok, Invalid if not open, Timeout on a bus error.
  Status next(ImuSample& out) override;
  const std::string& last_error() const override { return error_; }
  /// Replaces the time source (returns seconds).
  void set_clock(std::function<double()> clock_s) { clock_s_ = std::move(clock_s); }
  bool is_open() const { return fd_ >= 0; }

 private:
  bool select(uint8_t address);
  bool write_reg(uint8_t address, uint8_t reg, uint8_t value);
  bool read_regs(uint8_t address, uint8_t reg, uint8_t* out, size_t n);
  Status fail(Status s, const std::string& what);
  void close_device();

  Mpu9250Config config_;
  int fd_ = -1;
  int selected_ = -1;
  bool mag_ok_ = false;
  Eigen::Vector3d mag_adjust_ = Eigen::Vector3d::Ones();
  Eigen::Vector3d last_mag_ut_ = Eigen::Vector3d::Zero();  ///< chip (accel) frame
  bool have_mag_ = false;
  std::function<double()> clock_s_;
  std::string error_;
};

}  // namespace hm::fusion
