// Quadrature state table and 16-bit counter extension (hm/core/encoder.hpp), checked against an
// independent Gray-code reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "hm/core/encoder.hpp"

namespace {

// Position of a 2-bit Gray state along the forward sequence 00 -> 01 -> 11 -> 10.
int gray_position(int ab) {
  static const int kPos[4] = {0, 1, 3, 2};
  return kPos[ab];
}

TEST(QuadStep, AllSixteenTransitionsMatchGrayReference) {
  int forward = 0, backward = 0, still = 0, invalid = 0;
  for (int prev = 0; prev < 4; ++prev) {
    for (int cur = 0; cur < 4; ++cur) {
      const int d = ((gray_position(cur) - gray_position(prev)) % 4 + 4) % 4;
      const int expected = d == 0 ? 0 : d == 1 ? 1 : d == 3 ? -1 : hm::kQuadInvalid;
      EXPECT_EQ(hm::quad_step(static_cast<uint8_t>(prev), static_cast<uint8_t>(cur)), expected)
          << "prev " << prev << " cur " << cur;
      forward += expected == 1;
      backward += expected == -1;
      still += expected == 0;
      invalid += expected == hm::kQuadInvalid;
    }
  }
  EXPECT_EQ(forward, 4);
  EXPECT_EQ(backward, 4);
  EXPECT_EQ(still, 4);
  EXPECT_EQ(invalid, 4);
}

TEST(QuadStep, FullCyclesBothDirections) {
  const uint8_t seq[4] = {0b00, 0b01, 0b11, 0b10};
  int count = 0;
  for (int i = 0; i < 400; ++i) count += hm::quad_step(seq[i % 4], seq[(i + 1) % 4]);
  EXPECT_EQ(count, 400);
  for (int i = 0; i < 400; ++i) count += hm::quad_step(seq[(i + 1) % 4], seq[i % 4]);
  EXPECT_EQ(count, 0);
}

// Simulates a port: a wheel turning by random steps through its Gray states, decoded with
// quad_step into a wrapping uint16 counter, with occasional double steps (missed edges).
TEST(EncoderTracker, QuadratureRandomWalkAcrossManyWrapsMatchesTruePosition) {
  std::mt19937 rng(7);
  const uint8_t gray[4] = {0b00, 0b01, 0b11, 0b10};
  hm::hal::EncoderCounts raw{0, 0, 0};
  hm::EncoderTracker t(true);
  t.reset(raw);
  int64_t true_left = 0, true_right = 0;
  uint8_t ab_left = gray[0], ab_right = gray[0];
  int64_t decoded_left = 0;
  int expected_invalid = 0;
  for (int tick = 0; tick < 50000; ++tick) {
    // Between two reads each wheel moves up to +-30 edges, with a drift so the counter wraps.
    const int n_left = std::uniform_int_distribution<int>(-20, 30)(rng);
    const int n_right = std::uniform_int_distribution<int>(-30, 20)(rng);
    for (int k = 0; k < std::abs(n_left); ++k) {
      true_left += n_left > 0 ? 1 : -1;
      const uint8_t next = gray[((true_left % 4) + 4) % 4];
      const int8_t s = hm::quad_step(ab_left, next);
      ASSERT_NE(s, hm::kQuadInvalid);
      raw.left = static_cast<uint16_t>(raw.left + s);
      decoded_left += s;
      ab_left = next;
    }
    for (int k = 0; k < std::abs(n_right); ++k) {
      true_right += n_right > 0 ? 1 : -1;
      const uint8_t next = gray[((true_right % 4) + 4) % 4];
      raw.right = static_cast<uint16_t>(raw.right + hm::quad_step(ab_right, next));
      ab_right = next;
    }
    if (tick % 1000 == 999) {  // a glitch: the port sees two channels change at once
      raw.invalid = static_cast<uint16_t>(raw.invalid + 1);
      ++expected_invalid;
    }
    t.update(raw, uint32_t(tick) * 10u);
  }
  EXPECT_EQ(decoded_left, true_left);
  EXPECT_EQ(t.total().left, true_left);
  EXPECT_EQ(t.total().right, true_right);
  EXPECT_GT(true_left, 3 * 65536);    // the 16-bit counters wrapped several times ...
  EXPECT_LT(true_right, -3 * 65536);  // ... in both directions
  EXPECT_EQ(t.invalid_transitions(), expected_invalid);
}

TEST(EncoderTracker, WrapAroundAtSixteenBits) {
  hm::EncoderTracker t(true);
  t.reset(hm::hal::EncoderCounts{65530, 5, 0});
  const hm::WheelCounts d =
      t.update(hm::hal::EncoderCounts{4, 65531, 0}, 10);  // +10 and -10 across the wrap
  EXPECT_EQ(d.left, 10);
  EXPECT_EQ(d.right, -10);
  const hm::WheelCounts d2 =
      t.update(hm::hal::EncoderCounts{static_cast<uint16_t>(4 + 32767), 65531, 0}, 20);
  EXPECT_EQ(d2.left, 32767);  // the largest unambiguous step
  EXPECT_EQ(t.total().left, 32777);
}

TEST(EncoderTracker, SingleChannelTakesDirectionFromLastMotorCommand) {
  hm::EncoderTracker t(false);
  t.reset(hm::hal::EncoderCounts{65500, 100, 0});
  t.set_motor_direction(100, -100);
  hm::WheelCounts d = t.update(hm::hal::EncoderCounts{65535, 130, 0}, 10);
  EXPECT_EQ(d.left, 35);
  EXPECT_EQ(d.right, -30);
  t.set_motor_direction(0, 0);                          // coasting: keep the last direction
  d = t.update(hm::hal::EncoderCounts{9, 140, 0}, 20);  // wrapped: 10 edges
  EXPECT_EQ(d.left, 10);
  EXPECT_EQ(d.right, -10);
  t.set_motor_direction(-50, 80);
  d = t.update(hm::hal::EncoderCounts{19, 150, 0}, 30);
  EXPECT_EQ(d.left, -10);
  EXPECT_EQ(d.right, 10);
  EXPECT_EQ(t.total().left, 35);
  EXPECT_EQ(t.total().right, -30);
}

// A wheel told to reverse keeps turning the old way while its motor slows down. The plant below
// is host_sim's first-order lag (tau 80 ms) integrated in 1 ms steps; a single-channel encoder of
// 11 mm per edge counts |travel|. Taking the direction from the command at once counts the
// coasting edges backwards; the tracker's lag model gives them the right sign.
TEST(EncoderTracker, SingleChannelEdgesFollowTheMotorLagThroughReversals) {
  constexpr double kTauS = 0.080;
  constexpr double kEdgeM = 0.011;
  constexpr double kFullSpeedMps = 0.35;
  constexpr int16_t kDuty = 200;  // of kMotorDutyMax-style units; the sign is what matters
  hm::EncoderTracker lag(false, 80);
  hm::EncoderTracker naive(false, 0);
  hm::hal::EncoderCounts raw{0, 0, 0};
  lag.reset(raw, 0);
  naive.reset(raw, 0);
  double v_mps = 0.0;
  double pos_m = 0.0;   // signed travel of the left wheel
  double path_m = 0.0;  // |travel|, what the encoder counts
  uint16_t edges = 0;
  for (uint32_t ms = 0; ms < 60000; ms += 10) {
    // Chatter as behaviours do when their inputs flicker: forward 60 ms, back 200 ms. The wheel
    // never reaches full speed and its direction lags the command by a large part of each phase.
    const int16_t duty = ms % 260 < 60 ? kDuty : static_cast<int16_t>(-kDuty);
    lag.set_motor_direction(duty, 0);
    naive.set_motor_direction(duty, 0);
    const double target = kFullSpeedMps * (duty > 0 ? 1.0 : -1.0);
    for (int k = 0; k < 10; ++k) {  // 1 ms plant steps
      const double dv = (target - v_mps) * (0.001 / kTauS);
      const double ds = (v_mps + 0.5 * dv) * 0.001;
      v_mps += dv;
      pos_m += ds;
      path_m += std::fabs(ds);
    }
    edges = static_cast<uint16_t>(path_m / kEdgeM);
    raw.left = edges;
    lag.update(raw, ms + 10);
    naive.update(raw, ms + 10);
  }
  const double truth_edges = pos_m / kEdgeM;
  const double lag_err = std::fabs(double(lag.total().left) - truth_edges);
  const double naive_err = std::fabs(double(naive.total().left) - truth_edges);
  EXPECT_GT(edges, 300);  // the wheel went a long way back and forth
  // Measured: 1 edge off after 460 reversals; the command's sign alone is 305 edges off (and
  // counting every edge forwards would be 2063).
  EXPECT_LT(lag_err, 8.0);
  EXPECT_GT(naive_err, 100.0);
}

// The modelled speed reaches a small command after a large one (no dead band from the integer
// steps): full speed forward, then a crawl backwards; the crawl's edges count backwards.
TEST(EncoderTracker, SingleChannelLagReachesASlowReverse) {
  hm::EncoderTracker t(false, 80);
  hm::hal::EncoderCounts raw{0, 0, 0};
  t.reset(raw, 0);
  uint32_t ms = 0;
  t.set_motor_direction(255, 255);
  for (int k = 0; k < 100; ++k) t.update(raw, ms += 10);
  t.set_motor_direction(-5, 300);  // 300: beyond full scale, clamped
  for (int k = 0; k < 300; ++k) t.update(raw, ms += 10);
  raw.left = 10;
  raw.right = 10;
  const hm::WheelCounts d = t.update(raw, ms += 10);
  EXPECT_EQ(d.left, -10);
  EXPECT_EQ(d.right, 10);
}

}  // namespace
