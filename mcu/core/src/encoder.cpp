// Encoder count extension (see hm/core/encoder.hpp).
#include "hm/core/encoder.hpp"

#include "hm/core/util.hpp"

namespace hm {

namespace {
// a + b modulo 2^32 without signed overflow.
int32_t wrap_add(int32_t a, int32_t b) {
  return static_cast<int32_t>(static_cast<uint32_t>(a) + static_cast<uint32_t>(b));
}
}  // namespace

EncoderTracker::EncoderTracker(bool quadrature, uint16_t motor_tau_ms)
    : last_{0, 0, 0},
      total_{0, 0},
      last_ms_(0),
      invalid_(0),
      motor_tau_ms_(min_of<uint16_t>(motor_tau_ms, kMaxMotorTauMs)),
      cmd_left_(0),
      cmd_right_(0),
      speed_left_(0),
      speed_right_(0),
      dir_left_(1),
      dir_right_(1),
      quadrature_(quadrature) {}

void EncoderTracker::reset(const hal::EncoderCounts& raw, uint32_t now_ms) {
  last_ = raw;
  total_ = WheelCounts{0, 0};
  invalid_ = 0;
  last_ms_ = now_ms;
  speed_left_ = 0;
  speed_right_ = 0;
}

void EncoderTracker::set_motor_direction(int16_t left_duty, int16_t right_duty) {
  constexpr int16_t kLo = -hal::kMotorDutyMax;
  cmd_left_ = clamp<int16_t>(left_duty, kLo, hal::kMotorDutyMax);
  cmd_right_ = clamp<int16_t>(right_duty, kLo, hal::kMotorDutyMax);
}

int8_t EncoderTracker::advance(int16_t& speed_duty, int16_t cmd_duty, uint32_t dt_ms,
                               int8_t dir) const {
  if (motor_tau_ms_ == 0) return cmd_duty > 0 ? 1 : cmd_duty < 0 ? -1 : dir;
  // The lag tau * dv/dt = cmd - v over dt (rationale: encoder.hpp). 16-bit throughout: tau <=
  // kMaxMotorTauMs keeps 128 * dt < 65536, |gap| <= 2 * kMotorDutyMax keeps gap * 64 < 32768.
  const uint16_t tau2_ms = static_cast<uint16_t>(2u * motor_tau_ms_);
  const uint16_t dt = dt_ms > tau2_ms ? tau2_ms : static_cast<uint16_t>(dt_ms);
  const uint16_t den = static_cast<uint16_t>(tau2_ms + dt);
  const int16_t frac_q6 =
      static_cast<int16_t>(static_cast<uint16_t>(128u * dt + den / 2u) / den);  // rounded
  const int16_t before = speed_duty;
  const int16_t gap = static_cast<int16_t>(cmd_duty - before);
  int16_t step = static_cast<int16_t>(static_cast<int16_t>(gap * frac_q6) / 64);
  if (step == 0 && frac_q6 != 0) step = gap > 0 ? 1 : gap < 0 ? -1 : 0;  // no dead band
  speed_duty = static_cast<int16_t>(before + step);
  const int16_t mean2 = static_cast<int16_t>(before + speed_duty);  // its sign is the travel's
  return mean2 > 0 ? 1 : mean2 < 0 ? -1 : dir;
}

WheelCounts EncoderTracker::update(const hal::EncoderCounts& raw, uint32_t now_ms) {
  WheelCounts d;
  if (quadrature_) {
    // Two's complement difference of the wrapping counters, valid for |change| <= 32767.
    d.left = static_cast<int16_t>(static_cast<uint16_t>(raw.left - last_.left));
    d.right = static_cast<int16_t>(static_cast<uint16_t>(raw.right - last_.right));
  } else {
    const uint32_t dt_ms = now_ms - last_ms_;
    dir_left_ = advance(speed_left_, cmd_left_, dt_ms, dir_left_);
    dir_right_ = advance(speed_right_, cmd_right_, dt_ms, dir_right_);
    d.left = static_cast<int32_t>(static_cast<uint16_t>(raw.left - last_.left)) * dir_left_;
    d.right = static_cast<int32_t>(static_cast<uint16_t>(raw.right - last_.right)) * dir_right_;
  }
  last_ms_ = now_ms;
  invalid_ = static_cast<uint16_t>(invalid_ + static_cast<uint16_t>(raw.invalid - last_.invalid));
  last_ = raw;
  total_.left = wrap_add(total_.left, d.left);
  total_.right = wrap_add(total_.right, d.right);
  return d;
}

}  // namespace hm
