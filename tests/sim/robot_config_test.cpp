// Robot presets and config files: the three presets' contents, errors for bad configs, and the
// assembled SimRobot's determinism by seed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "hm/sim/robot_config.hpp"
#include "hm/sim/sim_error.hpp"

namespace fs = std::filesystem;
using namespace hm::sim;

TEST(RobotConfig, ThesisPreset) {
  const RobotConfig c = load_robot("thesis");
  EXPECT_EQ(c.name, "thesis");
  ASSERT_EQ(c.sonars.size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    const double want = std::remainder(45.0 * static_cast<double>(i), 360.0) * M_PI / 180.0;
    EXPECT_NEAR(std::remainder(c.sonars[i].yaw_rad - want, 2 * M_PI), 0.0, 1e-12) << i;
    EXPECT_FALSE(c.sonars[i].on_servo);
  }
  EXPECT_EQ(c.drive.encoder, EncoderType::Quadrature);
  EXPECT_DOUBLE_EQ(c.drive.wheel_diameter_m, 0.042);
  EXPECT_DOUBLE_EQ(c.drive.counts_per_rev, 48.0);
  EXPECT_FALSE(c.drive.encoder_on_motor_shaft);
  EXPECT_TRUE(c.has_imu);
  EXPECT_FALSE(c.has_servo);
  EXPECT_TRUE(c.light_sensors.empty());
  EXPECT_DOUBLE_EQ(c.sonar.min_range_m, 0.02);
  EXPECT_DOUBLE_EQ(c.sonar.max_range_m, 4.0);
  EXPECT_DOUBLE_EQ(c.sonar.noise_frac, 0.03);
}

TEST(RobotConfig, ThesisIdealPresetIsThesisWithoutErrors) {
  const RobotConfig t = load_robot("thesis");
  const RobotConfig c = load_robot("thesis_ideal");
  EXPECT_EQ(c.name, "thesis_ideal");
  // Every error term is zero.
  EXPECT_EQ(c.drive.left_diameter_error, 0.0);
  EXPECT_EQ(c.drive.right_diameter_error, 0.0);
  EXPECT_EQ(c.drive.base_width_error, 0.0);
  EXPECT_EQ(c.drive.slip_sigma_sqrt_m, 0.0);
  EXPECT_EQ(c.sonar.noise_frac, 0.0);
  ASSERT_TRUE(c.has_imu);
  EXPECT_EQ(c.imu.gyro_bias_sigma_rad_s, 0.0);
  EXPECT_EQ(c.imu.gyro_bias_rw_rad_s_sqrt_s, 0.0);
  EXPECT_EQ(c.imu.gyro_noise_rad_s, 0.0);
  EXPECT_EQ(c.imu.accel_bias_sigma_m_s2, 0.0);
  EXPECT_EQ(c.imu.accel_noise_m_s2, 0.0);
  EXPECT_EQ(c.imu.mag_noise_ut, 0.0);
  // The physics is the thesis robot's.
  EXPECT_EQ(c.drive.wheel_diameter_m, t.drive.wheel_diameter_m);
  EXPECT_EQ(c.drive.base_width_m, t.drive.base_width_m);
  EXPECT_EQ(c.drive.robot_radius_m, t.drive.robot_radius_m);
  EXPECT_EQ(c.drive.counts_per_rev, t.drive.counts_per_rev);
  EXPECT_EQ(c.drive.gear_ratio, t.drive.gear_ratio);
  EXPECT_EQ(c.drive.max_motor_rpm, t.drive.max_motor_rpm);
  EXPECT_EQ(c.drive.motor_tau_s, t.drive.motor_tau_s);
  EXPECT_EQ(c.drive.encoder, t.drive.encoder);
  EXPECT_EQ(c.sonar.cone_full_deg, t.sonar.cone_full_deg);
  EXPECT_EQ(c.sonar.rays, t.sonar.rays);
  EXPECT_EQ(c.sonar.critical_angle_deg, t.sonar.critical_angle_deg);
  EXPECT_EQ(c.sonar.max_range_m, t.sonar.max_range_m);
  EXPECT_EQ(c.sonar.crosstalk, t.sonar.crosstalk);
  EXPECT_EQ(c.sonar.crosstalk_window_us, t.sonar.crosstalk_window_us);
  EXPECT_EQ(c.sonar.crosstalk_max_sep_deg, t.sonar.crosstalk_max_sep_deg);
  ASSERT_EQ(c.sonars.size(), t.sonars.size());
  for (size_t i = 0; i < c.sonars.size(); ++i) {
    EXPECT_EQ(c.sonars[i].x_m, t.sonars[i].x_m) << i;
    EXPECT_EQ(c.sonars[i].y_m, t.sonars[i].y_m) << i;
    EXPECT_EQ(c.sonars[i].yaw_rad, t.sonars[i].yaw_rad) << i;
  }
  EXPECT_EQ(c.imu.disturbance_sources, t.imu.disturbance_sources);
}

TEST(RobotConfig, HandyboardPreset) {
  const RobotConfig c = load_robot("handyboard");
  EXPECT_EQ(c.name, "handyboard");
  ASSERT_EQ(c.sonars.size(), 1u);
  EXPECT_TRUE(c.sonars[0].on_servo);
  EXPECT_TRUE(c.has_servo);
  EXPECT_EQ(c.drive.encoder, EncoderType::SingleChannel);
  EXPECT_EQ(c.light_sensors.size(), 2u);
  EXPECT_EQ(c.ground_sensors.size(), 1u);
  EXPECT_FALSE(c.has_imu);
  // The file path form loads the same thing.
  const RobotConfig f = load_robot(default_robots_dir() + "/handyboard.yaml");
  EXPECT_EQ(f.name, "handyboard");
}

TEST(RobotConfig, BadConfigsGiveExactErrors) {
  const fs::path tmp =
      fs::temp_directory_path() / ("hm_robot_cfg_test_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string d = tmp.string() + "/";
  const std::string drive =
      "drive:\n  wheel_diameter_m: 0.042\n  base_width_m: 0.15\n  robot_radius_m: 0.1\n"
      "  counts_per_rev: 48\n  max_motor_rpm: 9600\n";
  const std::string sonar = "sonar:\n  mounts: [[0, 0, 0]]\n";
  struct Case {
    const char* name;
    std::string text;
    std::string problem;
  };
  const Case cases[] = {
      {"ok.yaml", "name: x\n" + drive + sonar, ""},
      {"noname.yaml", drive + sonar, "missing key 'name'"},
      {"nodrive.yaml", "name: x\n" + sonar, "missing key 'drive'"},
      {"nowheel.yaml",
       "name: x\ndrive:\n  base_width_m: 0.15\n  robot_radius_m: 0.1\n  counts_per_rev: 48\n"
       "  max_motor_rpm: 9600\n" +
           sonar,
       "missing key 'drive.wheel_diameter_m'"},
      {"typo.yaml", "name: x\n" + drive + "  wheel_diam: 3\n" + sonar,
       "unknown key 'drive.wheel_diam'"},
      {"toplevel.yaml", "name: x\n" + drive + sonar + "lidar: {}\n", "unknown key 'lidar'"},
      {"neg.yaml",
       "name: x\ndrive:\n  wheel_diameter_m: -1\n  base_width_m: 0.15\n  robot_radius_m: 0.1\n"
       "  counts_per_rev: 48\n  max_motor_rpm: 9600\n" +
           sonar,
       "bad value for 'drive.wheel_diameter_m': -1 is outside [0.001, 1]"},
      {"text.yaml", "name: x\n" + drive + "  motor_tau_s: slow\n" + sonar,
       "bad value for 'drive.motor_tau_s': expected a number"},
      {"enc.yaml", "name: x\n" + drive + "  encoder: optical\n" + sonar,
       "bad value for 'drive.encoder': expected quadrature or single, got 'optical'"},
      {"nosonar.yaml", "name: x\n" + drive, "missing key 'sonar.mounts'"},
      {"mount.yaml", "name: x\n" + drive + "sonar:\n  mounts: [[0, 0]]\n",
       "bad value for 'sonar.mounts': expected [[x_m, y_m, yaw_deg], ...]"},
      {"servo.yaml", "name: x\n" + drive + "sonar:\n  servo_mounts: [[0, 0, 0]]\n",
       "missing key 'servo' (sonar.servo_mounts needs it)"},
      {"range.yaml", "name: x\n" + drive + sonar + "  min_range_m: 5\n",
       "bad value for 'sonar.max_range_m': not above sonar.min_range_m"},
  };
  for (const Case& c : cases) {
    std::ofstream(tmp / c.name) << c.text;
    try {
      const RobotConfig r = load_robot(d + c.name);
      EXPECT_TRUE(c.problem.empty()) << c.name << " loaded";
    } catch (const SimError& e) {
      EXPECT_EQ(e.file(), d + c.name);
      EXPECT_EQ(e.problem(), c.problem) << c.name;
    }
  }
  try {
    load_robot("roomba");
    ADD_FAILURE() << "unknown preset loaded";
  } catch (const SimError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "roomba: unknown robot preset (known: thesis, thesis_ideal, handyboard, handyboard_ideal)");
  }
  try {
    load_robot(d + "absent.yaml");
    ADD_FAILURE();
  } catch (const SimError& e) {
    EXPECT_EQ(std::string(e.what()), d + "absent.yaml: cannot open file");
  }
  fs::remove_all(tmp);
}

TEST(SimRobot, WholeRobotIsDeterministicBySeed) {
  std::vector<int16_t> cells(300 * 300, 0);
  for (int i = 0; i < 300; ++i) {
    cells[static_cast<size_t>(i)] = cells[static_cast<size_t>(299 * 300 + i)] = 100;
    cells[static_cast<size_t>(i * 300)] = cells[static_cast<size_t>(i * 300 + 299)] = 100;
  }
  World w(300, 300, 0.01, Pose2{}, cells);
  w.set_lights({LightSource{2.5, 2.5, 0.3, 300.0}});
  auto trace = [&](const std::string& preset, uint64_t seed) {
    SimRobot r(load_robot(preset), w, Pose2{1.5, 1.5, 0.3}, seed);
    std::vector<double> out;
    for (int i = 0; i < 2000; ++i) {
      r.body.set_duty(0.6, 0.4);
      r.servo.set_target_rad(std::sin(i * 0.003));
      r.step(1000);
      if (i % 50 == 0) {
        for (size_t s = 0; s < r.sonars.size(); ++s)
          out.push_back(
              r.sonars.fire(s, r.body.now_us(), w, r.body.pose(), r.servo.angle_rad()).range_m);
        if (r.imu) {
          out.push_back(r.imu->gyro_z_rad_s(r.body.now_us(), r.truth()));
          out.push_back(r.imu->mag_ut(r.truth()).x);
        }
        for (auto& l : r.lights) out.push_back(l.read(w, r.body.pose()));
      }
      out.push_back(r.body.pose().x_m);
    }
    return out;
  };
  for (const char* p : {"thesis", "handyboard"}) {
    const auto a = trace(p, 1), b = trace(p, 1), c = trace(p, 2);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << p;
    EXPECT_NE(a, c) << p;
  }
}

TEST(SimRobot, IdealRobotMovesAndRangesTheSameForEverySeed) {
  std::vector<int16_t> cells(300 * 300, 0);
  for (int i = 0; i < 300; ++i) {
    cells[static_cast<size_t>(i)] = cells[static_cast<size_t>(299 * 300 + i)] = 100;
    cells[static_cast<size_t>(i * 300)] = cells[static_cast<size_t>(i * 300 + 299)] = 100;
  }
  const World w(300, 300, 0.01, Pose2{}, cells);
  auto trace = [&](uint64_t seed) {
    SimRobot r(load_robot("thesis_ideal"), w, Pose2{1.5, 1.5, 0.3}, seed);
    std::vector<double> out;
    for (int i = 0; i < 2000; ++i) {
      r.body.set_duty(0.6, 0.4);
      r.step(1000);
      if (i % 50 == 0) {
        for (size_t s = 0; s < r.sonars.size(); ++s)
          out.push_back(r.sonars.fire(s, r.body.now_us(), w, r.body.pose(), 0.0).range_m);
        out.push_back(r.imu->gyro_z_rad_s(r.body.now_us(), r.truth()));
      }
      out.push_back(r.body.pose().x_m);
      out.push_back(r.body.pose().theta_rad);
    }
    return out;
  };
  const auto a = trace(1), b = trace(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
}
