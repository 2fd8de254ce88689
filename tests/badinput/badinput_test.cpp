// Bad inputs (issue 8), one table per layer, each row with its exact error: world files (missing,
// truncated, huge, malformed, keys missing, bad start pose), robot configs (unknown preset, bad
// values), serial ports (missing, not a port, busy, not permitted, bad baud), a firmware with
// another schema hash, and out-of-range sonar readings inside the firmware core (rejected with a
// status, counted, no grid byte changed). The CLI side (exit codes and stderr of handymap-sim and
// handymap-bridge) is tests/badinput/run_cli_cases.sh with tests/badinput/cli_cases.tsv.
//
// Expected messages are written out from the loaders' documented formats ("<file>: <problem>"),
// not captured from a run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hm/core/grid.hpp"
#include "hm/core/sonar_ray.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

#if __has_include("hm/bridge/link/bridge_core.hpp")
#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/link/transport.hpp"
#include "hm/proto/frame.hpp"
#define HM_BADINPUT_HAVE_LINK 1
#else
#define HM_BADINPUT_HAVE_LINK 0
#endif

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("hm_badinput_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string le32(uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[size_t(i)] = char((v >> (8 * i)) & 0xFF);
  return s;
}
std::string be32(uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[size_t(i)] = char((v >> (8 * (3 - i))) & 0xFF);
  return s;
}

// A BMP header (BITMAPINFOHEADER, 24 bits, uncompressed) claiming w x h, with no pixel data.
std::string bmp_header(int32_t w, int32_t h) {
  return "BM" + le32(54) + le32(0) + le32(54) + le32(40) + le32(uint32_t(w)) + le32(uint32_t(h)) +
         std::string("\x01\x00\x18\x00", 4) + le32(0) + le32(0) + le32(2835) + le32(2835) +
         le32(0) + le32(0);
}

// A PNG chunk: length, type, data, CRC-32 of type and data (bitwise, as in the PNG spec).
std::string png_chunk(const std::string& type, const std::string& data) {
  const std::string body = type + data;
  uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : body) {
    crc ^= uint8_t(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return be32(uint32_t(data.size())) + body + be32(~crc);
}

// A PNG claiming w x h 8-bit gray: signature, IHDR and an empty IDAT (libpng reads the header
// up to the first IDAT before it reports the size).
std::string png_header(uint32_t w, uint32_t h) {
  return std::string("\x89PNG\r\n\x1a\n", 8) +
         png_chunk("IHDR", be32(w) + be32(h) + std::string("\x08\x00\x00\x00\x00", 5)) +
         png_chunk("IDAT", "");
}

const std::string kKeys =
    "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

// One world-loader row: the YAML (empty: not created) and its image; the exact SimError parts.
struct WorldCase {
  const char* name;
  std::string yaml;
  std::string image;  // written to <name>.img when not empty
  std::string file;   // relative to the temp folder
  std::string problem;
};

TEST(BadInput, WorldFilesGiveExactErrors) {
  const fs::path tmp = temp_dir("world");
  const std::string d = tmp.string() + "/";
  const std::string img = "image: x.img\n";
  const std::string of = " (image of " + d;
  const std::string p5_2x2 = std::string("P5\n2 2\n255\n") + std::string(4, '\xfe');
  const WorldCase cases[] = {
      {"missing", "", "", "missing.yaml", "cannot open file"},
      {"no_image_file", "image: gone.pgm\n" + kKeys, "", "gone.pgm",
       "cannot open image file" + of + "no_image_file.yaml)"},
      {"truncated_pgm", img + kKeys, "P5\n4 4\n255\n" + std::string(10, '\0'), "x.img",
       "truncated image: expected 16 bytes of pixel data, got 10" + of + "truncated_pgm.yaml)"},
      {"truncated_header", img + kKeys, "P5\n4 ", "x.img",
       "truncated image: no height" + of + "truncated_header.yaml)"},
      {"truncated_ascii", img + kKeys, "P2 3 1 255 0 0", "x.img",
       "truncated image: expected 3 samples, got 2" + of + "truncated_ascii.yaml)"},
      {"huge_pgm", img + kKeys, "P5\n100000 100000\n255\n\x00\x00\x00\x00", "x.img",
       "image too large: 100000x100000 pixels (limit 33554432)" + of + "huge_pgm.yaml)"},
      {"huge_ascii", img + kKeys, "P2 999999999 999999999 255 0", "x.img",
       "image too large: 999999999x999999999 pixels (limit 33554432)" + of + "huge_ascii.yaml)"},
      {"huge_png", img + kKeys, png_header(100000, 100000), "x.img",
       "image too large: 100000x100000 pixels (limit 33554432)" + of + "huge_png.yaml)"},
      {"huge_bmp", img + kKeys, bmp_header(65536, 65536), "x.img",
       "image too large: 65536x65536 pixels (limit 33554432)" + of + "huge_bmp.yaml)"},
      // Regression (fuzz_world): height INT32_MIN used to overflow on negation.
      {"bmp_int_min_height", img + kKeys, bmp_header(1, INT32_MIN), "x.img",
       "image too large: 1x2147483648 pixels (limit 33554432)" + of + "bmp_int_min_height.yaml)"},
      {"zero_size", img + kKeys, "P5 0 4 255\n", "x.img",
       "bad image size 0x4" + of + "zero_size.yaml)"},
      {"malformed_yaml", "image: [x.img\n", "", "malformed_yaml.yaml",
       "bad YAML: end of sequence flow not found (line 2)"},
      {"yaml_not_a_map", "- image\n- resolution\n", "", "yaml_not_a_map.yaml",
       "bad YAML: expected a mapping of keys"},
      {"empty_yaml", " ", "", "empty_yaml.yaml", "bad YAML: expected a mapping of keys"},
      {"no_image_key", kKeys, "", "no_image_key.yaml", "missing key 'image'"},
      {"no_resolution",
       img + "origin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
             "free_thresh: 0.196\n",
       "", "no_resolution.yaml", "missing key 'resolution'"},
      {"no_origin", img + "resolution: 0.1\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
       "", "no_origin.yaml", "missing key 'origin'"},
      {"no_negate",
       img + "resolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
             "free_thresh: 0.196\n",
       "", "no_negate.yaml", "missing key 'negate'"},
      {"no_occupied", img + "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\nfree_thresh: 0.196\n",
       "", "no_occupied.yaml", "missing key 'occupied_thresh'"},
      {"no_free", img + "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n",
       "", "no_free.yaml", "missing key 'free_thresh'"},
      {"origin_text",
       img + "resolution: 0.1\norigin: here\nnegate: 0\noccupied_thresh: 0.65\n"
             "free_thresh: 0.196\n",
       "", "origin_text.yaml", "bad value for 'origin': expected [x, y, yaw]"},
      {"resolution_inf",
       img + "resolution: .inf\norigin: [0, 0, 0]\nnegate: 0\n"
             "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
       "", "resolution_inf.yaml",
       "bad value for 'resolution': expected a positive number (m/cell)"},
      {"start_in_wall", img + kKeys + "start: [0.15, 0.05, 0]\n",
       std::string("P5\n3 1\n255\n\xfe\x00\xfe", 14), "start_in_wall.yaml",
       "start pose (0.150, 0.050) is inside a wall"},
      {"start_outside", img + kKeys + "start: [-0.05, 0.05, 0]\n", p5_2x2, "start_outside.yaml",
       "start pose (-0.050, 0.050) is outside the map"},
      // Regression (fuzz_world): a huge start coordinate used to overflow the cell conversion.
      {"start_far_away", img + kKeys + "start: [1e12, 0.05, 0]\n", p5_2x2, "start_far_away.yaml",
       "start pose (1000000000000.000, 0.050) is outside the map"},
      {"start_two_numbers", img + kKeys + "start: [0.05, 0.05]\n", p5_2x2, "start_two_numbers.yaml",
       "bad value for 'start': expected [x, y, theta]"},
  };
  for (const WorldCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string yaml_path = d + c.name + ".yaml";
    if (!c.yaml.empty()) write_file(yaml_path, c.yaml);
    if (!c.image.empty()) write_file(tmp / "x.img", c.image);
    try {
      hm::sim::load_world(yaml_path);
      ADD_FAILURE() << c.name << " loaded";
    } catch (const hm::sim::SimError& e) {
      EXPECT_EQ(e.file(), d + c.file);
      EXPECT_EQ(e.problem(), c.problem);
      EXPECT_EQ(std::string(e.what()), d + c.file + ": " + c.problem);
    }
  }
  fs::remove_all(tmp);
}

// Regression (fuzz_world): scale mode with occupied_thresh == free_thresh divided 0 by 0 for a
// pixel exactly at the threshold. Such a pixel is now the bottom of the scale (1); one darker is
// occupied, one lighter free.
TEST(BadInput, ScaleModeWithEqualThresholdsLoads) {
  const fs::path tmp = temp_dir("scale");
  // p = (255 - v) / 255: v = 153 gives exactly 0.4 in double? Use v = 255 - 102 = 153 and the
  // threshold computed from it so the equality holds bit for bit.
  const double thr = (255.0 - 153.0) / 255.0;
  char yaml[256];
  std::snprintf(yaml, sizeof yaml,
                "image: s.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\nmode: scale\n"
                "occupied_thresh: %.17g\nfree_thresh: %.17g\n",
                thr, thr);
  write_file(tmp / "s.yaml", yaml);
  write_file(tmp / "s.pgm", std::string("P5\n3 1\n255\n\x98\x99\x9a", 14));
  const hm::sim::World w = hm::sim::load_world((tmp / "s.yaml").string());
  EXPECT_EQ(w.cell(0, 0), hm::sim::kCellOccupied);  // 152: p above the threshold
  EXPECT_EQ(w.cell(1, 0), 1);                       // 153: p == both thresholds
  EXPECT_EQ(w.cell(2, 0), hm::sim::kCellFree);      // 154: p below
  fs::remove_all(tmp);
}

struct RobotCase {
  const char* name;
  std::string yaml;  // empty: name is a preset name, not a file
  std::string file;  // "" = the temp file
  std::string problem;
};

TEST(BadInput, RobotConfigsGiveExactErrors) {
  const fs::path tmp = temp_dir("robot");
  const std::string drive =
      "drive: {wheel_diameter_m: 0.05, base_width_m: 0.2, robot_radius_m: "
      "0.1, counts_per_rev: 10, max_motor_rpm: 100}\n";
  const std::string sonar = "sonar: {mounts: [[0, 0, 0]]}\n";
  const RobotCase cases[] = {
      {"tank", "", "tank",
       "unknown robot preset (known: thesis, thesis_ideal, handyboard, handyboard_ideal)"},
      {"Thesis", "", "Thesis",
       "unknown robot preset (known: thesis, thesis_ideal, handyboard, handyboard_ideal)"},
      {"missing.yaml", "", "missing.yaml", "cannot open file"},
      {"negative_wheel", "name: r\ndrive: {wheel_diameter_m: -1}\n" + sonar, "",
       "bad value for 'drive.wheel_diameter_m': -1 is outside [0.001, 1]"},
      {"text_wheel", "name: r\ndrive: {wheel_diameter_m: big}\n" + sonar, "",
       "bad value for 'drive.wheel_diameter_m': expected a number"},
      {"bad_encoder",
       "name: r\n" + drive.substr(0, drive.size() - 2) + ", encoder: optical}\n" + sonar, "",
       "bad value for 'drive.encoder': expected quadrature or single, got 'optical'"},
      {"unknown_key", "name: r\n" + drive + sonar + "wings: 2\n", "", "unknown key 'wings'"},
      {"no_drive", "name: r\n" + sonar, "", "missing key 'drive'"},
      {"no_mounts", "name: r\n" + drive, "", "missing key 'sonar.mounts'"},
      {"ranges_swapped",
       "name: r\n" + drive +
           "sonar: {mounts: [[0, 0, 0]], min_range_m: 2, "
           "max_range_m: 1}\n",
       "", "bad value for 'sonar.max_range_m': not above sonar.min_range_m"},
      {"mount_shape", "name: r\n" + drive + "sonar: {mounts: [[0, 0]]}\n", "",
       "bad value for 'sonar.mounts': expected [[x_m, y_m, yaw_deg], ...]"},
      {"servo_without_servo", "name: r\n" + drive + "sonar: {servo_mounts: [[0, 0, 0]]}\n", "",
       "missing key 'servo' (sonar.servo_mounts needs it)"},
      {"bad_flag", "name: r\n" + drive + "sonar: {mounts: [[0, 0, 0]], crosstalk: maybe}\n", "",
       "bad value for 'sonar.crosstalk': expected true or false"},
      // Regression (fuzz_robot): a non-scalar key made the unknown-key check throw a yaml-cpp
      // conversion error instead of a SimError.
      {"sequence_key", "name: r\n" + drive.substr(0, drive.size() - 2) + ", [x]: 1}\n" + sonar, "",
       "bad key in 'drive': expected a name"},
      {"sequence_key_top", "name: r\n" + drive + sonar + "? [a, b]\n: 1\n", "",
       "bad key in the top level: expected a name"},
  };
  for (const RobotCase& c : cases) {
    SCOPED_TRACE(c.name);
    std::string arg = c.name;
    std::string file = c.file;
    if (!c.yaml.empty()) {
      arg = (tmp / (std::string(c.name) + ".yaml")).string();
      write_file(arg, c.yaml);
      file = arg;
    } else if (file == "missing.yaml") {
      arg = (tmp / "missing.yaml").string();
      file = arg;
    }
    try {
      hm::sim::load_robot(arg);
      ADD_FAILURE() << c.name << " loaded";
    } catch (const hm::sim::SimError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_EQ(e.problem(), c.problem);
    }
  }
  fs::remove_all(tmp);
}

// ---- firmware: sonar readings outside the sensor's range ----

struct ReadingCase {
  const char* name;
  hm::RangeSample reading;
  hm::Status expect;
  uint16_t hm::SonarStats::*counter;
};

TEST(BadInput, FirmwareRejectsOutOfRangeReadingsWithoutWriting) {
  const hm::SonarModel& model = hm::kDefaultSonarModel;
  using S = hm::SonarStats;
  const ReadingCase cases[] = {
      {"zero", {0, hm::Status::Ok}, hm::Status::BelowMinRange, &S::below_min},
      {"one_below_min",
       {uint16_t(model.min_range_mm - 1), hm::Status::Ok},
       hm::Status::BelowMinRange,
       &S::below_min},
      {"one_above_max",
       {uint16_t(model.max_range_mm + 1), hm::Status::Ok},
       hm::Status::AboveMaxRange,
       &S::above_max},
      {"max_u16", {0xFFFF, hm::Status::Ok}, hm::Status::AboveMaxRange, &S::above_max},
      {"flagged_invalid", {1000, hm::Status::Invalid}, hm::Status::Invalid, &S::invalid},
      {"flagged_timeout", {1000, hm::Status::Timeout}, hm::Status::Invalid, &S::invalid},
      {"flagged_bad_crc", {0, hm::Status::BadCrc}, hm::Status::Invalid, &S::invalid},
      {"flagged_busy_huge", {0xFFFF, hm::Status::Busy}, hm::Status::Invalid, &S::invalid},
  };
  hm::Grid<64, 64> grid(-32, -32);
  hm::GridView& g = grid.view();
  const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{0, 0, 0});
  hm::SonarStats stats{};
  // Observed cells first, so "nothing written" is checked against a map with content.
  for (int i = 0; i < 8; ++i) {
    const hm::SonarMount m = hm::make_sonar_mount(0, 0, hm::bam16_t(i * 8192));
    ASSERT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::Ok}, model, stats), hm::Status::Ok);
  }
  const std::vector<uint8_t> before(grid.raw(), grid.raw() + grid.kBytes);
  const hm::SonarMount m = hm::make_sonar_mount(0, 0, 0);
  for (const ReadingCase& c : cases) {
    SCOPED_TRACE(c.name);
    const hm::SonarStats s0 = stats;
    EXPECT_EQ(hm::sonar_update(g, f, m, c.reading, model, stats), c.expect);
    EXPECT_EQ(stats.*c.counter, s0.*c.counter + 1);
    const int changed = (stats.below_min - s0.below_min) + (stats.above_max - s0.above_max) +
                        (stats.invalid - s0.invalid) + (stats.hits - s0.hits) +
                        (stats.no_echo - s0.no_echo) + (stats.out_of_window - s0.out_of_window);
    EXPECT_EQ(changed, 1) << "exactly one counter moves";
    EXPECT_EQ(stats.cells, s0.cells);
    EXPECT_EQ(std::vector<uint8_t>(grid.raw(), grid.raw() + grid.kBytes), before);
  }
}

#if HM_BADINPUT_HAVE_LINK

// ---- bridge: serial ports and the firmware's schema hash ----

// A pseudo-terminal master; the slave path is a character device the bridge accepts as a port.
struct Pty {
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master >= 0 && ::grantpt(master) == 0 && ::unlockpt(master) == 0) slave = ::ptsname(master);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
  int master = -1;
  std::string slave;
};

struct PortCase {
  const char* name;
  std::string path;
  int baud;
  hm::link::SerialError kind;
  std::string error;
};

TEST(BadInput, SerialPortsGiveExactErrors) {
  const fs::path tmp = temp_dir("serial");
  const std::string plain = (tmp / "not_a_port").string();
  write_file(plain, "x");
  ::chmod(plain.c_str(), 0);
  Pty busy;
  if (busy.slave.empty()) GTEST_SKIP() << "no pseudo-terminals here";
  const int holder = ::open(busy.slave.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(holder, 0);
  ASSERT_EQ(::flock(holder, LOCK_EX | LOCK_NB), 0);  // what a running bridge holds
  const PortCase cases[] = {
      {"missing", "/dev/ttyNOPE", 115200, hm::link::SerialError::NotFound,
       "serial port /dev/ttyNOPE: not found"},
      // A regular file with mode 000: root bypasses the permission bits, everybody else gets
      // them too late to matter, since the type check comes first.
      {"plain_file_mode_000", plain, 115200, hm::link::SerialError::NotASerialPort,
       "serial port " + plain + ": not a character device"},
      {"not_a_terminal", "/dev/null", 115200, hm::link::SerialError::NotASerialPort,
       "serial port /dev/null: not a terminal device"},
      {"busy", busy.slave, 115200, hm::link::SerialError::Busy,
       "serial port " + busy.slave + ": busy (another program has it open)"},
      {"baud_12345", busy.slave, 12345, hm::link::SerialError::UnsupportedBaud,
       "serial port " + busy.slave +
           ": unsupported baud rate 12345 (supported: " + hm::link::supported_baud_list() + ")"},
      {"baud_zero", "/dev/ttyNOPE", 0, hm::link::SerialError::UnsupportedBaud,
       "serial port /dev/ttyNOPE: unsupported baud rate 0 (supported: " +
           hm::link::supported_baud_list() + ")"},
  };
  for (const PortCase& c : cases) {
    SCOPED_TRACE(c.name);
    hm::link::SerialTransport t;
    const hm::Status s = t.open(c.path, c.baud);
    EXPECT_EQ(s, c.kind == hm::link::SerialError::Busy ? hm::Status::Busy : hm::Status::Invalid);
    EXPECT_EQ(t.error_kind(), c.kind);
    EXPECT_EQ(t.last_error(), c.error);
    EXPECT_FALSE(t.is_open());
  }
  ::close(holder);
  fs::remove_all(tmp);
}

// Permission denied needs a user the permission bits apply to: as root, a child drops to
// nobody (65534) and opens a pty slave owned by root with mode 0600.
TEST(BadInput, SerialPortNotPermittedForAnotherUser) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to switch to an unprivileged user";
  Pty pty;
  if (pty.slave.empty()) GTEST_SKIP() << "no pseudo-terminals here";
  ASSERT_EQ(::chmod(pty.slave.c_str(), 0600), 0);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    hm::link::SerialTransport t;
    t.open(pty.slave, 115200);
    const std::string msg = std::to_string(static_cast<int>(t.error_kind())) + "|" + t.last_error();
    if (::write(fds[1], msg.data(), msg.size()) < 0) ::_exit(3);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[256];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) got.append(buf, size_t(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const size_t bar = got.find('|');
  ASSERT_NE(bar, std::string::npos) << got;
  EXPECT_EQ(got.substr(0, bar),
            std::to_string(static_cast<int>(hm::link::SerialError::PermissionDenied)));
  EXPECT_EQ(got.substr(bar + 1),
            "serial port " + pty.slave +
                ": permission denied (add your user to the 'dialout' group, or check the node's "
                "mode)");
}

std::string hex8(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

TEST(BadInput, FirmwareWithAnotherSchemaHashIsRefusedByName) {
  struct HashCase {
    const char* name;
    uint16_t version;
    uint32_t hash;
    std::string refusal;
  };
  const uint32_t mine = hm::proto::kSchemaHash;
  const HashCase cases[] = {
      {"one_bit", hm::proto::kProtocolVersion, mine ^ 1u,
       "firmware refused: schema hash 0x" + hex8(mine ^ 1u) + " differs from the bridge's 0x" +
           hex8(mine)},
      {"zero", hm::proto::kProtocolVersion, 0u,
       "firmware refused: schema hash 0x00000000 differs from the bridge's 0x" + hex8(mine)},
      {"other_version", uint16_t(hm::proto::kProtocolVersion + 1), mine,
       "firmware refused: protocol version " + std::to_string(hm::proto::kProtocolVersion + 1) +
           " differs from the bridge's " + std::to_string(hm::proto::kProtocolVersion)},
  };
  for (const HashCase& c : cases) {
    SCOPED_TRACE(c.name);
    hm::link::BridgeConfig cfg;
    cfg.explore = "none";
    cfg.stats_log_period_s = 0.0;
    hm::link::BridgeCore core(cfg);
    hm::proto::Hello h{};
    h.protocol_version = c.version;
    h.schema_hash = c.hash;
    h.grid_w_cells = 96;
    h.grid_h_cells = 96;
    h.cell_mm = 50;
    h.count_max = 14;
    h.sonar_count = 8;
    uint8_t wire[hm::proto::kMaxWireFrameBytes];
    size_t n = 0;
    ASSERT_EQ(hm::proto::encode_frame(h, 0, wire, sizeof wire, &n), hm::Status::Ok);
    core.on_bytes(wire, n, 0.0);
    EXPECT_FALSE(core.linked());
    EXPECT_EQ(core.handshake_error(), c.refusal);
    EXPECT_EQ(hm::link::handshake_refusal(c.version, c.hash), c.refusal);
  }
}

#endif  // HM_BADINPUT_HAVE_LINK

}  // namespace
