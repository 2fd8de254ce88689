#include <gtest/gtest.h>
#include "hm/core/util.hpp"
TEST(Util, SatAdd) { EXPECT_EQ(hm::sat_add_u8(14, 3, 15), 15); }
