// Runner: lockstep echo injection, UART pacing, firmware compatibility, truth frame, preview and
// the sensor log format. References are computed here independently (speed of sound, hand-made
// grids), never taken from the runner.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hm/app/app.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"
#include "hm/sim/runner.hpp"
#include "hm/sim/sensor_log.hpp"
#include "hm/sim/session.hpp"
#include "hm/sim/sim_error.hpp"

namespace {

using namespace hm::sim;

const std::string kSrc = HM_SOURCE_DIR;

/// Decodes everything the firmware sends; answers nothing (so the firmware stays Idle).
class RecordingPeer final : public LinkPeer {
 public:
  void from_firmware(const uint8_t* data, size_t n, double now_s) override {
    bytes += n;
    if (n > max_chunk) max_chunk = n;
    (void)now_s;
    for (size_t i = 0; i < n; ++i) {
      hm::proto::Frame f;
      if (decoder.push(data[i], &f) == hm::Status::Ok) types.push_back(f.type);
    }
  }
  void to_firmware(double now_s, std::vector<uint8_t>& out) override {
    // Flood the firmware with pings to exercise the downstream rate limit.
    if (flood && now_s > 0.01) {
      for (int k = 0; k < 4; ++k) {
        hm::proto::Ping p;
        p.token = ++token;
        uint8_t buf[hm::proto::kMaxWireFrameBytes];
        size_t n = 0;
        if (enc.encode(p, buf, sizeof(buf), &n) == hm::Status::Ok)
          out.insert(out.end(), buf, buf + n);
      }
    }
  }
  hm::proto::FrameDecoder<256, uint32_t> decoder;
  hm::proto::FrameEncoder enc;
  std::vector<hm::proto::MsgType> types;
  size_t bytes = 0;
  size_t max_chunk = 0;
  bool flood = false;
  uint32_t token = 0;
};

TEST(RunnerCompat, ThesisRunsHandyboardIsRefused) {
  const RobotConfig thesis = load_robot("thesis");
  EXPECT_EQ(firmware_compatibility(thesis), "");
  const RobotConfig hb = load_robot("handyboard");
  const std::string why = firmware_compatibility(hb);
  EXPECT_NE(why.find("servo"), std::string::npos) << why;
  EXPECT_NE(why.find("handyboard"), std::string::npos) << why;
}

TEST(RunnerCompat, DriveAdaptedToFirmwareKeepsTopSpeed) {
  RobotConfig r = load_robot("thesis");
  const double pi = 3.14159265358979323846;
  const double v0 =
      r.drive.max_motor_rpm / r.drive.gear_ratio / 60.0 * pi * r.drive.wheel_diameter_m;
  adapt_drive_to_firmware(r);
  const FirmwareGeometry g = firmware_geometry();
  EXPECT_DOUBLE_EQ(r.drive.wheel_diameter_m, g.wheel_diameter_m);
  EXPECT_DOUBLE_EQ(r.drive.base_width_m, g.base_width_m);
  const double v1 =
      r.drive.max_motor_rpm / r.drive.gear_ratio / 60.0 * pi * r.drive.wheel_diameter_m;
  EXPECT_NEAR(v1, v0, 1e-9);
  EXPECT_EQ(adapt_drive_to_firmware(r), "");  // already matching: no note
}

TEST(RunnerLockstep, EchoesMatchRangesAndUartIsPaced) {
  const World world = load_world(kSrc + "/host_sim/worlds/lab_arena.yaml");
  RobotConfig robot = load_robot("thesis");
  adapt_drive_to_firmware(robot);
  RunnerOptions opt;
  opt.seed = 3;
  opt.max_sim_s = 3.0;
  Runner r(world, robot, opt);
  RecordingPeer peer;
  peer.flood = true;
  r.set_peer(&peer);
  EXPECT_EQ(r.run(), StopReason::MaxTime);
  EXPECT_NEAR(r.now_s(), 3.0, 1e-9);

  // The first frame on the wire is the boot Hello.
  ASSERT_FALSE(peer.types.empty());
  EXPECT_EQ(peer.types.front(), hm::proto::MsgType::Hello);
  // 115200 8N1: 11520 bytes/s each way, at most one step's worth (11.52 B) per step + 1 saved.
  EXPECT_LE(peer.bytes, static_cast<size_t>(11520 * 3.0 + 13));
  EXPECT_LE(peer.max_chunk, 13u);
  EXPECT_LE(r.bytes_to_firmware(), static_cast<uint64_t>(11520 * 3.0 + 13));
  EXPECT_GT(r.bytes_to_firmware(), static_cast<uint64_t>(11520 * 2.5));  // the flood saturates it

  // Echo widths: round trip at 343.2 m/s (20 C), independent of the model's own conversion.
  const double c_m_s = 331.3 * std::sqrt(1.0 + 20.0 / 273.15);
  int echoes = 0, timeouts = 0;
  for (const SensorRecord& rec : r.log().records) {
    if (rec.kind != RecordKind::Sonar) continue;
    EXPECT_EQ(rec.rise_delay_us, kEchoRiseDelayUs);
    if (rec.echo) {
      ++echoes;
      const double want_us = 2.0 * rec.range_mm / 1000.0 / c_m_s * 1e6;
      EXPECT_NEAR(rec.width_us, want_us, 0.002 * want_us + 4.0) << "range " << rec.range_mm;
    } else {
      ++timeouts;
      EXPECT_EQ(rec.width_us, robot.sonar.timeout_us);
    }
  }
  EXPECT_GT(echoes, 50);
  // The firmware turned them into readings (the last few may still be in flight).
  EXPECT_GE(hm::app::app_status().sonar_readings + hm::app::app_status().sonar_rejected + 8u,
            static_cast<unsigned>(echoes + timeouts));
}

TEST(RunnerTruth, RotatedStartFrameByHand) {
  // 10 x 6 cells of 0.1 m, one occupied cell (7, 2) centred at world (0.75, 0.25).
  std::vector<int16_t> cells(60, kCellFree);
  cells[2 * 10 + 7] = kCellOccupied;
  const World w(10, 6, 0.1, Pose2{}, cells);
  // Start at (0.55, 0.25) facing +y: map x = world dy, map y = -world dx.
  const hm::mapping::TruthGrid t =
      truth_in_map_frame(w, Pose2{0.55, 0.25, 3.14159265358979323846 / 2});
  EXPECT_EQ(t.width, 6);
  EXPECT_EQ(t.height, 10);
  EXPECT_NEAR(t.origin_x_m, -0.25, 1e-9);
  EXPECT_NEAR(t.origin_y_m, -0.45, 1e-9);
  int occupied = 0;
  for (int32_t j = 0; j < t.height; ++j) {
    for (int32_t i = 0; i < t.width; ++i) {
      const auto k =
          static_cast<hm::mapping::CellClass>(t.cells[static_cast<size_t>(j * t.width + i)]);
      EXPECT_NE(k, hm::mapping::CellClass::Unknown);
      if (k == hm::mapping::CellClass::Occupied) {
        ++occupied;
        EXPECT_EQ(i, 2);  // map point (0.0, -0.2)
        EXPECT_EQ(j, 2);
      }
    }
  }
  EXPECT_EQ(occupied, 1);
}

TEST(RunnerPreview, CharactersAndRobot) {
  hm::mapping::MapConfig mc;
  mc.resolution_m = 0.05;
  hm::mapping::GlobalMap m(mc);
  m.add_logodds(hm::mapping::Cell{0, 0}, 4.0);
  m.add_logodds(hm::mapping::Cell{1, 0}, -4.0);
  EXPECT_EQ(ascii_preview(m, hm::mapping::Point2{0.125, 0.025}), "#.R\n");
  // 250 cells wide: at most 100 columns.
  m.add_logodds(hm::mapping::Cell{249, 0}, 4.0);
  const std::string p = ascii_preview(m, hm::mapping::Point2{0.125, 0.025});
  EXPECT_LE(p.find('\n'), 100u);
  EXPECT_EQ(p.front(), 'R');  // cells 0..2 share the first column with the robot
}

TEST(RunnerSensorLog, RoundTripAndErrors) {
  SensorLog log;
  log.meta["seed"] = "7";
  SensorRecord s;
  s.t_us = 1000;
  s.kind = RecordKind::Sonar;
  s.id = 3;
  s.rise_delay_us = 460;
  s.width_us = 5831;
  s.echo = true;
  s.range_mm = 1001;
  s.true_range_mm = 1000;
  SensorRecord e;
  e.t_us = 2000;
  e.kind = RecordKind::Encoder;
  e.enc[0] = 65535;
  e.enc[1] = 7;
  SensorRecord i;
  i.t_us = 2000;
  i.kind = RecordKind::Imu;
  i.id = 1;
  i.imu = ImuRecord{2000, 0.1 / 3.0, -9.80665, 1e-300, true, 20.123456789012345, -44.0};
  SensorRecord end;
  end.t_us = 3000;
  end.kind = RecordKind::End;
  log.records = {s, e, i, end};
  const std::string path = ::testing::TempDir() + "runner_log_test.csv";
  ASSERT_EQ(write_sensor_log(log, path), "");
  const SensorLog back = read_sensor_log(path);
  EXPECT_EQ(back.meta.at("seed"), "7");
  ASSERT_EQ(back.records.size(), 4u);
  EXPECT_EQ(back.records[0].width_us, 5831u);
  EXPECT_EQ(back.records[0].id, 3);
  EXPECT_EQ(back.records[1].enc[0], 65535);
  EXPECT_EQ(back.records[2].imu.gyro_z_rad_s, 0.1 / 3.0);  // %.17g round-trips exactly
  EXPECT_EQ(back.records[2].imu.accel_y_m_s2, 1e-300);
  EXPECT_TRUE(back.records[2].imu.has_mag);
  EXPECT_EQ(back.records[3].kind, RecordKind::End);

  std::FILE* f = std::fopen(path.c_str(), "ab");
  std::fputs("4000,bogus,0,,,,,\n", f);
  std::fclose(f);
  try {
    read_sensor_log(path);
    FAIL() << "expected SimError";
  } catch (const SimError& err) {
    EXPECT_EQ(err.file(), path);
    EXPECT_NE(err.problem().find("unknown kind 'bogus'"), std::string::npos) << err.problem();
  }
  EXPECT_THROW(read_sensor_log(path + ".missing"), SimError);
}

}  // namespace
