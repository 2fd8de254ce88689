// The bridge's mirror of the firmware's HIMM window (window_mirror.hpp): GridDelta values are
// counts of observed cells (the code is count + 1), the window keeps its cells across a scroll,
// and window.pgm shows it north up.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hm/bridge/link/window_mirror.hpp"

namespace hm::link {
namespace {

proto::GridDelta delta(int16_t ox, int16_t oy) {
  proto::GridDelta d{};
  d.origin_x_cells = ox;
  d.origin_y_cells = oy;
  return d;
}

void add(proto::GridDelta& d, uint16_t index, uint8_t count) {
  d.cells[d.count].cell_index = index;
  d.cells[d.count].value = count;
  ++d.count;
}

TEST(WindowMirror, DeltaCountsBecomeCodesAndObservedFreeIsKept) {
  WindowMirror m;
  m.reset(4, 3);
  EXPECT_FALSE(m.valid());
  proto::GridDelta d = delta(10, 20);
  add(d, 0, 0);   // observed free: code 1, not "never observed"
  add(d, 5, 3);   // (1, 1), count 3: code 4
  add(d, 12, 7);  // outside a 4 x 3 window: ignored
  m.apply(d);
  ASSERT_TRUE(m.valid());
  EXPECT_EQ(m.origin_x_cells(), 10);
  EXPECT_EQ(m.origin_y_cells(), 20);
  EXPECT_EQ(m.code(0, 0), 1);
  EXPECT_EQ(m.code(1, 1), 4);
  EXPECT_EQ(m.code(3, 2), 0);
  EXPECT_EQ(m.observed_cells(), 2u);
  // A later delta lowers a count to 0: the cell becomes observed free again, not stale.
  proto::GridDelta d2 = delta(10, 20);
  add(d2, 5, 0);
  m.apply(d2);
  EXPECT_EQ(m.code(1, 1), 1);
}

TEST(WindowMirror, AScrollKeepsTheCellsThatStayAndClearsThoseThatEnter) {
  WindowMirror m;
  m.reset(4, 3);
  proto::GridDelta d = delta(10, 20);
  add(d, 5, 3);   // global (11, 21)
  add(d, 11, 9);  // global (13, 22)
  m.apply(d);
  m.apply(delta(11, 19));             // one column east, one row south
  EXPECT_EQ(m.code(0, 2), 4);         // global (11, 21)
  EXPECT_EQ(m.observed_cells(), 1u);  // (13, 22) left the window (y 19..21)
  for (int32_t y = 0; y < 3; ++y) EXPECT_EQ(m.code(3, y), 0) << y;  // the column that entered
  m.reset(4, 3);  // a new Hello: nothing until the firmware resends its window
  EXPECT_FALSE(m.valid());
  EXPECT_EQ(m.observed_cells(), 0u);
}

TEST(WindowMirror, ImagesAreNorthUpWithUnknownFreeAndCeilingShades) {
  WindowMirror m;
  const std::string pgm = ::testing::TempDir() + "window_test.pgm";
  const std::string png = ::testing::TempDir() + "window_test.png";
  m.reset(2, 2);
  EXPECT_FALSE(write_window_images(m, 10, pgm, png).ok);  // no delta yet
  proto::GridDelta d = delta(0, 0);
  add(d, 0, 0);   // (0, 0) free
  add(d, 3, 10);  // (1, 1) at the ceiling
  m.apply(d);
  const mapping::IoResult r = write_window_images(m, 10, pgm, png);
  ASSERT_TRUE(r.ok) << r.error;
  std::ifstream f(pgm, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string header = "P5\n2 2\n255\n";
  ASSERT_EQ(bytes.size(), header.size() + 4);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  // Row 0 of the image is the window's top row (y = 1): unknown, black; then y = 0: white,
  // unknown.
  EXPECT_EQ(uint8_t(bytes[header.size() + 0]), 205);
  EXPECT_EQ(uint8_t(bytes[header.size() + 1]), 0);
  EXPECT_EQ(uint8_t(bytes[header.size() + 2]), 254);
  EXPECT_EQ(uint8_t(bytes[header.size() + 3]), 205);
  std::ifstream p(png, std::ios::binary);
  char sig[8] = {};
  p.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::remove(pgm.c_str());
  std::remove(png.c_str());
  // The shared writer refuses pixels that do not fill the size, and writes nothing.
  EXPECT_FALSE(mapping::write_gray_images(pgm, png, 2, 2, {1, 2, 3}, 1).ok);
  EXPECT_FALSE(std::ifstream(pgm).good());
}

}  // namespace
}  // namespace hm::link
