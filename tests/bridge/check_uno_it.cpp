// handymap-bridge --check against the Uno's check image (the reduced app without the grid, with
// the self-test: handymap-fw-check) on the simulated HAL: one sonar on the sweep servo, whose
// readings come per servo step, and single-channel encoders, which count up whichever way a wheel
// turns. On a stand the sonars see no turn, so the wheels pass with their direction unverified.
#include <gtest/gtest.h>

#include <string>

#include "check_rig.hpp"

namespace hm::check {
namespace {

TEST(CheckUno, TheCheckImageOnAStandPassesItsSweptSonarAndSingleChannelWheels) {
  StandRig rig(0, false);
  sim::SimBoard& b = sim::SimBoard::instance();
  b.set_adc(hal::AdcChannel::LightLeft, 600);
  b.set_adc(hal::AdcChannel::LightRight, 650);
  b.set_adc(hal::AdcChannel::Ground, 300);
  rig.run(40.0);
  ASSERT_EQ(rig.check.status(), CheckStatus::Done) << rig.check.failure();
  const auto& items = rig.check.items();
  EXPECT_EQ(std::string(rig.check.hello().board_name), "uno");
  ASSERT_EQ(items.size(), 1u + 2u + 3u);
  EXPECT_EQ(item(items, "sonar 0").verdict, Verdict::Pass) << item(items, "sonar 0").hint;
  EXPECT_NE(item(items, "sonar 0").measured.find("700-70"), std::string::npos)
      << item(items, "sonar 0").measured;
  for (const char* w : {"left wheel", "right wheel"}) {
    EXPECT_EQ(item(items, w).verdict, Verdict::Pass) << w;
    EXPECT_NE(item(items, w).measured.find("single-channel encoder"), std::string::npos) << w;
    EXPECT_NE(item(items, w).hint.find("direction is not verified"), std::string::npos) << w;
  }
  EXPECT_EQ(item(items, "light sensor left").verdict, Verdict::Pass);
  EXPECT_EQ(item(items, "ground sensor").verdict, Verdict::Pass);
  ASSERT_EQ(rig.check.evidence().echoes_seen.size(), 1u);  // the sweep's steps are one sonar
  EXPECT_GT(rig.check.evidence().echoes_seen[0], 20);
}

TEST(CheckUno, AnUnpluggedSweepSonarFailsWithTheUnosPins) {
  StandRig rig(1u, false);
  rig.run(40.0);
  ASSERT_EQ(rig.check.status(), CheckStatus::Done) << rig.check.failure();
  const CheckItem& s = item(rig.check.items(), "sonar 0");
  EXPECT_EQ(s.verdict, Verdict::Fail);
  const std::string echo = header_pin("uno", "sonar 0 echo");
  ASSERT_FALSE(echo.empty());
  EXPECT_NE(s.hint.find("check ECHO on " + echo), std::string::npos) << s.hint;
  EXPECT_NE(s.hint.find("of the sweep"), std::string::npos) << s.hint;
}

}  // namespace
}  // namespace hm::check
