// HC-SR04 echo timing (see hm/core/hcsr04.hpp; derivation at the end).
#include "hm/core/hcsr04.hpp"

#include "hm/core/util.hpp"
#include "hm/hal/sonar.hpp"

namespace hm {

namespace {
constexpr uint32_t kTriggerPulseUs = 10;
// Signed time from b to a on the wrapping microsecond clock.
int32_t since(uint32_t a_us, uint32_t b_us) {
  return static_cast<int32_t>(a_us - b_us);
}
}  // namespace

SoundSpeed sound_speed_from_temp(int16_t temp_dc) {
  // q = c in 0.1 mm/s = 3313000 + 606 * T(0.1 C); result = q / 2e7 mm per echo us, in Q32:
  // q * 2^32 / 2e7 = q * 2^24 / 78125, by long division in 12-bit steps (all in 32 bits).
  const int32_t t = clamp<int32_t>(temp_dc, -400, 850);
  const uint32_t q = static_cast<uint32_t>(3313000 + 606 * t);
  const uint32_t a = q / 78125u;
  const uint32_t r0 = q % 78125u;
  const uint32_t n1 = r0 << 12;
  const uint32_t d1 = n1 / 78125u;
  const uint32_t n2 = (n1 % 78125u) << 12;
  const uint32_t d2 = (n2 + 78125u / 2u) / 78125u;
  return SoundSpeed{(a << 24) + (d1 << 12) + d2};
}

uint16_t range_mm_from_echo(uint32_t echo_us, SoundSpeed c) {
  const uint32_t e = echo_us > 65535u ? 65535u : echo_us;
  const uint32_t hi = c.mm_per_echo_us_q32 >> 16;
  const uint32_t lo = c.mm_per_echo_us_q32 & 0xFFFFu;
  const uint32_t range_q16 = e * hi + ((e * lo) >> 16);
  return static_cast<uint16_t>((range_q16 + 0x8000u) >> 16);
}

void Hcsr04::init(uint8_t sensor) {
  sensor_ = sensor;
  phase_ = Phase::Idle;
  glitches_ = 0;
}

Status Hcsr04::fire(uint32_t now_us) {
  if (phase_ != Phase::Idle) return Status::Busy;
  hal::sonar_trigger(sensor_, true);
  t0_us_ = now_us;
  phase_ = Phase::Trigger;
  return Status::Ok;
}

void Hcsr04::poll(uint32_t now_us, const Hcsr04Params& p) {
  switch (phase_) {
    case Phase::Trigger:
      if (since(now_us, t0_us_) >= static_cast<int32_t>(kTriggerPulseUs)) {
        hal::sonar_trigger(sensor_, false);
        t0_us_ = now_us;
        phase_ = Phase::WaitRise;
      }
      break;
    case Phase::WaitRise:
    case Phase::WaitFall:
      if (since(now_us, t0_us_) > static_cast<int32_t>(p.cfg.timeout_us)) {
        const bool echo_high = phase_ == Phase::WaitFall;
        finish(Status::NoEcho, 0, p);
        if (echo_high) phase_ = Phase::Holdoff;
      }
      break;
    case Phase::Holdoff:
      if (since(now_us, t0_us_) > static_cast<int32_t>(p.cfg.timeout_us) + p.cfg.holdoff_us)
        phase_ = Phase::Done;
      break;
    case Phase::Idle:
    case Phase::Done:
      break;
  }
}

void Hcsr04::on_edge(const hal::SonarEdge& e, const Hcsr04Params& p) {
  switch (phase_) {
    case Phase::WaitRise:
      if (e.level != 0 && since(e.t_us, t0_us_) >= 0) {
        rise_us_ = e.t_us;
        phase_ = Phase::WaitFall;
        return;
      }
      break;
    case Phase::WaitFall:
      if (e.level == 0) {
        const uint32_t echo_us = e.t_us - rise_us_;
        if (since(e.t_us, t0_us_) > static_cast<int32_t>(p.cfg.timeout_us)) {
          finish(Status::NoEcho, 0,
                 p);  // the fall came after the deadline but before poll() saw it
        } else {
          const uint16_t r = range_mm_from_echo(echo_us, p.speed);
          finish(r < p.cfg.min_range_mm
                     ? Status::BelowMinRange
                     : (r > p.cfg.max_range_mm ? Status::AboveMaxRange : Status::Ok),
                 echo_us, p);
        }
        return;
      }
      rise_us_ = e.t_us;  // double rising edge: a fall was lost or the line bounced; restart
      break;
    case Phase::Holdoff:
      if (e.level == 0) {
        phase_ = Phase::Done;  // the sensor gave up its echo; the NoEcho reading stands
        return;
      }
      break;
    case Phase::Idle:
    case Phase::Trigger:
    case Phase::Done:
      break;
  }
  glitches_ = static_cast<uint16_t>(glitches_ + 1u);
}

void Hcsr04::finish(Status s, uint32_t echo_us, const Hcsr04Params& p) {
  echo_us_ = echo_us;
  range_mm_ = s == Status::NoEcho ? 0 : range_mm_from_echo(echo_us, p.speed);
  status_ = s;
  phase_ = Phase::Done;
}

bool Hcsr04::take(SonarReading* out) {
  if (phase_ != Phase::Done) return false;
  *out = SonarReading{t0_us_, echo_us_, range_mm_, sensor_, status_};
  phase_ = Phase::Idle;
  return true;
}

}  // namespace hm

// Derivation. Sound travels to the target and back, so range = echo_us * c / 2. With c in
// 0.1 mm/s, q = 3313000 + 606 * T_dC (0.606 m/s per C = 60.6 mm/s per 0.1 C = 606 in 0.1 mm/s
// per 0.1 C), range_mm = echo_us * q / (2 * 10 * 10^6) = echo_us * q / 2e7. The factor q / 2e7
// (about 0.1717 mm/us) is kept in Q32 (error < 2^-32 mm/us, < 1.6e-5 mm at 65535 us); the
// product splits the factor in 16-bit halves, truncating < 1 Q16 LSB (1.5e-5 mm) before the
// final rounding. 20 C: q = 3434200, 1 / (q / 2e7) = 58.24 us per cm of range.
