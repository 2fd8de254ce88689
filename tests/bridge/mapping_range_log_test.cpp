// Range logs (docs/log-format.md): the reader takes what the format allows and refuses the rest
// with the line, whole; the replay maps each reading at its pose, in the first pose's frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "hm/bridge/mapping/range_log.hpp"

namespace hm::mapping {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kHeader =
    "# handymap-log 1\n"
    "# source a test\n"
    "# range 0.1 3.0\n"
    "# sonar 0.05 0 0 30\n"
    "# sonar 0 0 90 30 swept\n"
    "t_s,x_m,y_m,theta_rad,r0_m,r1_m,pan1_deg\n";

TEST(RangeLog, ReadsMountsRangesNoEchoesAndPans) {
  const std::string path = write_temp(
      "ok.csv", std::string(kHeader) + "0.0,1.0,2.0,0.5,1.25,,10\n0.2,1.1,2.0,0.5,nan,0.05,-20\n");
  RangeLog log;
  std::string error;
  ASSERT_TRUE(read_range_log(path, log, error)) << error;
  EXPECT_EQ(log.source, "a test");
  EXPECT_DOUBLE_EQ(log.min_range_m, 0.1);
  EXPECT_DOUBLE_EQ(log.max_range_m, 3.0);
  ASSERT_EQ(log.mounts.size(), 2u);
  EXPECT_DOUBLE_EQ(log.mounts[0].x_m, 0.05);
  EXPECT_NEAR(log.mounts[1].theta_rad, 0.5 * geo::kPi, 1e-12);
  EXPECT_NEAR(log.mounts[1].half_angle_rad, 15.0 * geo::kDegToRad, 1e-12);
  EXPECT_FALSE(log.swept[0]);
  EXPECT_TRUE(log.swept[1]);
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(log.rows[0].range_m[0], 1.25);
  EXPECT_TRUE(std::isnan(log.rows[0].range_m[1]));  // empty field: no echo
  EXPECT_TRUE(std::isnan(log.rows[1].range_m[0]));  // nan: no echo
  ASSERT_EQ(log.rows[1].pan_rad.size(), 1u);
  EXPECT_NEAR(log.rows[1].pan_rad[0], -20.0 * geo::kDegToRad, 1e-12);
}

struct BadLog {
  const char* name;
  std::string text;
  const char* error;  // expected substring, with the line number
};

class RangeLogBad : public ::testing::TestWithParam<BadLog> {};

TEST_P(RangeLogBad, IsRefusedWholeWithItsLine) {
  const BadLog& c = GetParam();
  const std::string path = write_temp(std::string(c.name) + ".csv", c.text);
  RangeLog log;
  log.rows.resize(3);  // stale content must not survive a refusal
  std::string error;
  EXPECT_FALSE(read_range_log(path, log, error));
  EXPECT_NE(error.find(c.error), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_TRUE(log.rows.empty());
  EXPECT_TRUE(log.mounts.empty());
}

const std::string kRow = "0.0,0,0,0,1.0,1.0,0\n";

INSTANTIATE_TEST_SUITE_P(
    Inputs, RangeLogBad,
    ::testing::Values(
        BadLog{"no_magic", "t_s,x_m\n", ":1: not a HandyMap range log"},
        BadLog{"empty", "", ":1: empty file"},
        BadLog{"no_sonar", "# handymap-log 1\nt_s,x_m,y_m,theta_rad\n", ":2: no '# sonar' line"},
        BadLog{"bad_sonar", "# handymap-log 1\n# sonar 0 0 0\n", ":2: sonar line needs"},
        BadLog{"bad_flag", "# handymap-log 1\n# sonar 0 0 0 30 spinning\n", ":2: sonar line needs"},
        BadLog{"bad_cone", "# handymap-log 1\n# sonar 0 0 0 200\n", ":2: sonar line needs"},
        BadLog{"bad_range", "# handymap-log 1\n# range 3 1\n", ":2: range line needs"},
        BadLog{"no_pan_column",
               "# handymap-log 1\n# sonar 0 0 0 30 swept\nt_s,x_m,y_m,theta_rad,r0_m\n",
               ":3: column line must be"},
        BadLog{"short_row", std::string(kHeader) + kRow + "0.1,0,0,0,1.0,1.0\n",
               ":8: expected 7 fields, got 6"},
        BadLog{"bad_number", std::string(kHeader) + "0.0,x,0,0,1,1,0\n",
               ":7: field 2 ('x') is not a number"},
        BadLog{"infinite", std::string(kHeader) + "0.0,inf,0,0,1,1,0\n", ":7: field 2"},
        BadLog{"negative_range", std::string(kHeader) + "0.0,0,0,0,-1,1,0\n",
               ":7: range of sonar 0 ('-1')"},
        BadLog{"bad_pan", std::string(kHeader) + "0.0,0,0,0,1,1,left\n",
               ":7: pan of sonar 1 ('left')"},
        BadLog{"backwards", std::string(kHeader) + "1.0,0,0,0,1,1,0\n0.5,0,0,0,1,1,0\n",
               ":8: time goes backwards"},
        BadLog{"late_sonar", std::string(kHeader) + "# sonar 0 0 0 30\n",
               ":7: sonar lines must come before the column line"}),
    [](const ::testing::TestParamInfo<BadLog>& i) { return std::string(i.param.name); });

TEST(RangeLog, AMissingFileSaysSo) {
  RangeLog log;
  std::string error;
  EXPECT_FALSE(read_range_log(::testing::TempDir() + "/no_such_log.csv", log, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

TEST(RangeLog, ReplayMapsInTheFirstPosesFrameAndCountsReadings) {
  // The robot starts at (5, 5) facing +y; a wall 1 m ahead of it is seen by the forward sonar.
  const std::string path =
      write_temp("replay.csv",
                 "# handymap-log 1\n# range 0.1 3.0\n# sonar 0 0 0 30\nt_s,x_m,y_m,theta_rad,r0_m\n"
                 "0.0,5,5,1.5707963267948966,1.0\n0.1,5,5,1.5707963267948966,1.0\n"
                 "0.2,5,5,1.5707963267948966,\n0.3,5,5,1.5707963267948966,0.05\n"
                 "0.4,5,5.5,1.5707963267948966,0.5\n");
  RangeLog log;
  std::string error;
  ASSERT_TRUE(read_range_log(path, log, error)) << error;
  GlobalMap map(range_log_map_config(log, 0.05));
  const RangeLogReplayStats st = replay_range_log(log, map);
  EXPECT_EQ(st.rows, 5u);
  EXPECT_EQ(st.readings, 4u);
  EXPECT_EQ(st.echoes, 3u);
  EXPECT_EQ(st.no_echoes, 1u);
  EXPECT_EQ(st.too_short, 1u);
  EXPECT_NEAR(st.path_m, 0.5, 1e-9);
  ASSERT_EQ(st.trajectory.size(), 5u);
  // In the first pose's frame the robot starts at the origin and drives along +x.
  EXPECT_NEAR(st.trajectory.back().x_m, 0.5, 1e-9);
  EXPECT_NEAR(st.trajectory.back().y_m, 0.0, 1e-9);
  // The wall is 1 m ahead along +x: before it free, at it occupied evidence.
  EXPECT_EQ(map.cell_class(map.cell_of(0.5, 0.0)), CellClass::Free);
  EXPECT_GT(map.logodds(map.cell_of(1.02, 0.0)), 0.0);
  EXPECT_EQ(map.cell_class(map.cell_of(0.0, 1.0)), CellClass::Unknown);  // nothing seen at +y
  const auto rep = range_log_report(path, log, st, map);
  EXPECT_EQ(rep["rows"], 5);
  EXPECT_EQ(rep["readings"], 4);
  EXPECT_DOUBLE_EQ(rep["cell_mm"].get<double>(), 50.0);
  // Three echoes leave the wall cells short of Occupied; the cells before it are Free.
  EXPECT_GT(rep["known_cells"].get<int64_t>(), 10);
  EXPECT_EQ(rep["occupied_cells"].get<int64_t>(), 0);
}

}  // namespace
}  // namespace hm::mapping
