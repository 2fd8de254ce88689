// Encoder count extension (see hm/core/encoder.hpp).
#include "hm/core/encoder.hpp"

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
      motor_tau_ms_(motor_tau_ms),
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
  cmd_left_ = left_duty;
  cmd_right_ = right_duty;
}

int8_t EncoderTracker::advance(int16_t& speed, int16_t cmd, uint32_t dt_ms, int8_t dir) const {
  if (motor_tau_ms_ == 0) return cmd > 0 ? 1 : cmd < 0 ? -1 : dir;
  // tau * dv/dt = cmd - v over dt by the trapezoid rule: v moves by the fraction
  // dt / (tau + dt / 2) of the gap (1 - exp(-dt / tau) to within 0.1 % at dt = tau / 8; 1 from
  // dt = 2 tau on), in 1/64 steps. 16-bit throughout: |gap| <= 2 * 255, times 64 < 32768.
  const uint16_t tau2 = static_cast<uint16_t>(2u * motor_tau_ms_);
  const uint16_t dt = dt_ms > tau2 ? tau2 : static_cast<uint16_t>(dt_ms);
  const int16_t frac_q6 = static_cast<int16_t>(static_cast<uint16_t>(128u * dt) / (tau2 + dt));
  const int16_t before = speed;
  const int16_t gap = static_cast<int16_t>(cmd - before);
  speed = static_cast<int16_t>(before + static_cast<int16_t>(gap * frac_q6) / 64);
  const int16_t mean2 = static_cast<int16_t>(before + speed);  // its sign is the travel's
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
