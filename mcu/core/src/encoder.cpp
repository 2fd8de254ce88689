// Encoder count extension (see hm/core/encoder.hpp).
#include "hm/core/encoder.hpp"

namespace hm {

namespace {
// a + b modulo 2^32 without signed overflow.
int32_t wrap_add(int32_t a, int32_t b) {
  return static_cast<int32_t>(static_cast<uint32_t>(a) + static_cast<uint32_t>(b));
}
}  // namespace

EncoderTracker::EncoderTracker(bool quadrature)
    : last_{0, 0, 0},
      total_{0, 0},
      invalid_(0),
      dir_left_(1),
      dir_right_(1),
      quadrature_(quadrature) {}

void EncoderTracker::reset(const hal::EncoderCounts& raw) {
  last_ = raw;
  total_ = WheelCounts{0, 0};
  invalid_ = 0;
}

void EncoderTracker::set_motor_direction(int16_t left_duty, int16_t right_duty) {
  if (left_duty != 0) dir_left_ = left_duty > 0 ? 1 : -1;
  if (right_duty != 0) dir_right_ = right_duty > 0 ? 1 : -1;
}

WheelCounts EncoderTracker::update(const hal::EncoderCounts& raw) {
  WheelCounts d;
  if (quadrature_) {
    // Two's complement difference of the wrapping counters, valid for |change| <= 32767.
    d.left = static_cast<int16_t>(static_cast<uint16_t>(raw.left - last_.left));
    d.right = static_cast<int16_t>(static_cast<uint16_t>(raw.right - last_.right));
  } else {
    d.left = static_cast<int32_t>(static_cast<uint16_t>(raw.left - last_.left)) * dir_left_;
    d.right = static_cast<int32_t>(static_cast<uint16_t>(raw.right - last_.right)) * dir_right_;
  }
  invalid_ = static_cast<uint16_t>(invalid_ + static_cast<uint16_t>(raw.invalid - last_.invalid));
  last_ = raw;
  total_.left = wrap_add(total_.left, d.left);
  total_.right = wrap_add(total_.right, d.right);
  return d;
}

}  // namespace hm
