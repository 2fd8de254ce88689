// The raw input stream of a run (sensors.csv): every echo pulse, the encoder counters the firmware
// read, ADC values and IMU samples, with their simulated times. Written by a simulated run, read
// back by --replay, which feeds the same inputs to the firmware and the bridge.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace hm::sim {

/// Kinds of records (the CSV's `kind` column).
enum class RecordKind : uint8_t { Sonar, Encoder, Adc, Imu, End };

/// One IMU sample as the bridge receives it (base_link).
struct ImuRecord {
  uint64_t t_us = 0;
  double gyro_z_rad_s = 0.0;
  double accel_x_m_s2 = 0.0;
  double accel_y_m_s2 = 0.0;
  bool has_mag = false;
  double mag_x_ut = 0.0;
  double mag_y_ut = 0.0;
};

/// One line of the stream. Which fields mean something depends on kind (see the CSV header).
struct SensorRecord {
  uint64_t t_us = 0;
  RecordKind kind = RecordKind::End;
  uint8_t id = 0;               ///< sonar index (Sonar), 1 = has magnetometer (Imu)
  uint32_t rise_delay_us = 0;   ///< Sonar: echo rise after the trigger fall
  uint32_t width_us = 0;        ///< Sonar: echo pulse width (the timeout width when no echo)
  bool echo = false;            ///< Sonar: an echo came back
  uint32_t range_mm = 0;        ///< Sonar: measured range (0 when none)
  uint32_t true_range_mm = 0;   ///< Sonar: noise-free range (0 when none)
  uint16_t enc[3] = {0, 0, 0};  ///< Encoder: left, right raw counters, invalid transitions
  uint16_t adc[3] = {0, 0, 0};  ///< Adc: light left, light right, ground (10 bit)
  ImuRecord imu;                ///< Imu
};

/// The whole stream plus its header (key=value pairs: step_us, seed, world, robot, explore, ...).
struct SensorLog {
  std::map<std::string, std::string> meta;
  std::deque<SensorRecord>
      records;  ///< in time order (ties in recording order; a deque: no copy as it grows)
};

/// Writes @p log to @p path. Returns "" or an error naming the file.
std::string write_sensor_log(const SensorLog& log, const std::string& path);
/// Reads @p path. Throws SimError(path, problem) naming the line on a malformed file.
SensorLog read_sensor_log(const std::string& path);

}  // namespace hm::sim
