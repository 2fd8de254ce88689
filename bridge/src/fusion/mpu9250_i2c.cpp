// MPU-9250 over Linux I2C (i2c-dev): register map from the InvenSense MPU-9250 register map
// RM-MPU-9250A-00 rev 1.6 and the AK8963 datasheet. Rationale at the end of the file.
#include "hm/bridge/fusion/imu.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

namespace hm::fusion {

namespace {

constexpr double kGravity_m_s2 = 9.80665;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// MPU-9250 registers.
constexpr uint8_t kSmplrtDiv = 0x19;
constexpr uint8_t kConfig = 0x1A;
constexpr uint8_t kGyroConfig = 0x1B;
constexpr uint8_t kAccelConfig = 0x1C;
constexpr uint8_t kAccelConfig2 = 0x1D;
constexpr uint8_t kIntPinCfg = 0x37;
constexpr uint8_t kAccelXoutH = 0x3B;
constexpr uint8_t kUserCtrl = 0x6A;
constexpr uint8_t kPwrMgmt1 = 0x6B;
constexpr uint8_t kPwrMgmt2 = 0x6C;
constexpr uint8_t kWhoAmI = 0x75;
// AK8963 (behind the bypass multiplexer).
constexpr uint8_t kMagAddress = 0x0C;
constexpr uint8_t kMagWia = 0x00;  // reads 0x48
constexpr uint8_t kMagSt1 = 0x02;
constexpr uint8_t kMagHxl = 0x03;
constexpr uint8_t kMagCntl1 = 0x0A;
constexpr uint8_t kMagAsax = 0x10;
constexpr double kMagUtPerLsb16 = 0.15;  // 16-bit output

int range_code(int value, const int (&table)[4]) {
  for (int i = 0; i < 4; ++i) {
    if (table[i] == value) return i;
  }
  return -1;
}

constexpr int kAccelRanges[4] = {2, 4, 8, 16};
constexpr int kGyroRanges[4] = {250, 500, 1000, 2000};

int16_t be16(const uint8_t* p) {
  return static_cast<int16_t>((p[0] << 8) | p[1]);
}
int16_t le16(const uint8_t* p) {
  return static_cast<int16_t>((p[1] << 8) | p[0]);
}

std::string hex8(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", v & 0xFFu);
  return buf;
}

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

Mpu9250Reading mpu9250_decode(const uint8_t burst[14], int accel_range_g, int gyro_range_dps) {
  const double accel_lsb_per_g = 32768.0 / accel_range_g;
  const double gyro_lsb_per_dps = 32768.0 / gyro_range_dps;
  Mpu9250Reading r;
  for (int i = 0; i < 3; ++i) {
    r.accel_m_s2(i) = be16(burst + 2 * i) / accel_lsb_per_g * kGravity_m_s2;
    r.gyro_rad_s(i) = be16(burst + 8 + 2 * i) / gyro_lsb_per_dps * kDegToRad;
  }
  r.temp_c = be16(burst + 6) / 333.87 + 21.0;
  return r;
}

Mpu9250I2c::Mpu9250I2c() : clock_s_(monotonic_s) {}

Mpu9250I2c::~Mpu9250I2c() {
  close_device();
}

void Mpu9250I2c::close_device() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  selected_ = -1;
}

Status Mpu9250I2c::fail(Status s, const std::string& what) {
  error_ = what;
  return s;
}

bool Mpu9250I2c::select(uint8_t address) {
  if (selected_ == address) return true;
  if (::ioctl(fd_, I2C_SLAVE, static_cast<unsigned long>(address)) < 0) return false;
  selected_ = address;
  return true;
}

bool Mpu9250I2c::write_reg(uint8_t address, uint8_t reg, uint8_t value) {
  const uint8_t buf[2] = {reg, value};
  return select(address) && ::write(fd_, buf, 2) == 2;
}

bool Mpu9250I2c::read_regs(uint8_t address, uint8_t reg, uint8_t* out, size_t n) {
  if (!select(address) || ::write(fd_, &reg, 1) != 1) return false;
  return ::read(fd_, out, n) == static_cast<ssize_t>(n);
}

Status Mpu9250I2c::open(const Mpu9250Config& config) {
  close_device();
  error_.clear();
  config_ = config;
  const int accel_code = range_code(config.accel_range_g, kAccelRanges);
  const int gyro_code = range_code(config.gyro_range_dps, kGyroRanges);
  if (accel_code < 0 || gyro_code < 0 || config.dlpf_cfg > 7)
    return fail(Status::Invalid, "MPU-9250: unsupported accel/gyro range or DLPF setting");
  fd_ = ::open(config.device.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    return fail(Status::Invalid, "MPU-9250: cannot open I2C device " + config.device + ": " +
                                     std::strerror(e) +
                                     " (is i2c-dev loaded and the bus enabled?)");
  }
  if (!select(config.address)) {
    const int e = errno;
    close_device();
    return fail(Status::Invalid,
                "MPU-9250: ioctl(I2C_SLAVE) on " + config.device + ": " + std::strerror(e));
  }
  const std::string where = config.device + " address " + hex8(config.address);
  uint8_t who = 0;
  if (!read_regs(config.address, kWhoAmI, &who, 1)) {
    const int e = errno;
    close_device();
    return fail(Status::Timeout,
                "MPU-9250: no answer reading WHO_AM_I on " + where + ": " + std::strerror(e));
  }
  if (who != 0x71 && who != 0x73) {
    close_device();
    return fail(Status::Mismatch, "MPU-9250: WHO_AM_I on " + where + " is " + hex8(who) +
                                      ", expected 0x71 (MPU-9250) or 0x73 (MPU-9255)");
  }
  const uint8_t gyro_fs = static_cast<uint8_t>(gyro_code << 3);
  const uint8_t accel_fs = static_cast<uint8_t>(accel_code << 3);
  const bool ok = write_reg(config.address, kPwrMgmt1, 0x80) &&  // reset
                  (::usleep(100000) == 0) &&
                  write_reg(config.address, kPwrMgmt1, 0x01) &&  // PLL clock, awake
                  write_reg(config.address, kPwrMgmt2, 0x00) &&  // all axes on
                  write_reg(config.address, kConfig, config.dlpf_cfg) &&
                  write_reg(config.address, kSmplrtDiv, 4) &&  // 1 kHz / (1 + 4) = 200 Hz
                  write_reg(config.address, kGyroConfig, gyro_fs) &&
                  write_reg(config.address, kAccelConfig, accel_fs) &&
                  write_reg(config.address, kAccelConfig2, 0x03) &&  // accel DLPF 41 Hz
                  write_reg(config.address, kUserCtrl, 0x00) &&      // I2C master off
                  write_reg(config.address, kIntPinCfg, 0x02);       // bypass to AK8963
  if (!ok) {
    const int e = errno;
    close_device();
    return fail(Status::Timeout, "MPU-9250: configuring " + where + " failed: " + std::strerror(e));
  }
  mag_ok_ = false;
  have_mag_ = false;
  if (config.enable_mag) {
    uint8_t wia = 0;
    uint8_t asa[3] = {0, 0, 0};
    mag_ok_ = read_regs(kMagAddress, kMagWia, &wia, 1) && wia == 0x48 &&
              write_reg(kMagAddress, kMagCntl1, 0x00) && (::usleep(10000) == 0) &&
              write_reg(kMagAddress, kMagCntl1, 0x0F) && (::usleep(10000) == 0) &&  // fuse ROM
              read_regs(kMagAddress, kMagAsax, asa, 3) && write_reg(kMagAddress, kMagCntl1, 0x00) &&
              (::usleep(10000) == 0) &&
              write_reg(kMagAddress, kMagCntl1, 0x16);  // 16-bit, continuous 100 Hz
    if (!mag_ok_) {
      close_device();
      return fail(Status::Timeout, "MPU-9250: AK8963 magnetometer (0x0c) on " + config.device +
                                       " did not answer; set enable_mag = false to run without");
    }
    for (int i = 0; i < 3; ++i) mag_adjust_(i) = (asa[i] - 128) / 256.0 + 1.0;
  }
  return Status::Ok;
}

Status Mpu9250I2c::next(ImuSample& out) {
  if (fd_ < 0) return fail(Status::Invalid, "MPU-9250: next() before a successful open()");
  uint8_t burst[14];
  if (!read_regs(config_.address, kAccelXoutH, burst, sizeof burst)) {
    const int e = errno;
    return fail(Status::Timeout,
                "MPU-9250: burst read on " + config_.device + ": " + std::strerror(e));
  }
  const double t_s = clock_s_();
  const Mpu9250Reading r = mpu9250_decode(burst, config_.accel_range_g, config_.gyro_range_dps);
  if (mag_ok_) {
    uint8_t st1 = 0;
    uint8_t m[7];  // HXL..HZH, ST2 (reading ST2 releases the data registers)
    if (read_regs(kMagAddress, kMagSt1, &st1, 1) && (st1 & 0x01) != 0 &&
        read_regs(kMagAddress, kMagHxl, m, sizeof m) && (m[6] & 0x08) == 0) {
      // AK8963 axes: x = chip y, y = chip x, z = -chip z.
      last_mag_ut_ = Eigen::Vector3d(le16(m + 2) * kMagUtPerLsb16 * mag_adjust_(1),
                                     le16(m) * kMagUtPerLsb16 * mag_adjust_(0),
                                     -le16(m + 4) * kMagUtPerLsb16 * mag_adjust_(2));
      have_mag_ = true;
    }
  }
  const Eigen::Matrix3d& R = config_.mount.base_from_imu;
  const Eigen::Vector3d gyro = R * r.gyro_rad_s;
  const Eigen::Vector3d accel = R * r.accel_m_s2;
  out = ImuSample{};
  out.time_s = t_s;
  out.gyro_z_rad_s = gyro.z();
  out.accel_x_m_s2 = accel.x();
  out.accel_y_m_s2 = accel.y();
  if (have_mag_) {
    const Eigen::Vector3d mag = R * last_mag_ut_;
    out.has_mag = true;
    out.mag_x_ut = mag.x();
    out.mag_y_ut = mag.y();
  }
  return Status::Ok;
}

}  // namespace hm::fusion

// Rationale. Full scale: LSB per unit = 32768 / range (131 LSB/(deg/s) at 250 deg/s, 16384 LSB/g
// at 2 g), as in the register map's sensitivity table. Temperature: T = raw / 333.87 + 21 degC.
// The AK8963 sensitivity adjustment is (ASA - 128) / 256 + 1, read once in fuse-ROM mode; its
// axes are swapped relative to the accel/gyro die, so the reading is mapped into the chip frame
// before the mount rotation. ST2 bit 3 (HOFL) flags a saturated magnetometer sample, dropped.
