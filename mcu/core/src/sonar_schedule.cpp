// Sonar firing schedule (see hm/core/sonar_schedule.hpp).
#include "hm/core/sonar_schedule.hpp"

#include "hm/core/util.hpp"
#include "hm/hal/motor.hpp"
#include "hm/hal/sonar.hpp"

namespace hm {

namespace {
uint8_t gcd_u8(uint8_t a, uint8_t b) {
  while (b != 0) {
    const uint8_t t = static_cast<uint8_t>(a % b);
    a = b;
    b = t;
  }
  return a;
}
}  // namespace

Status SonarScheduler::init(const SonarScheduleConfig& sched, const Hcsr04Config& sensor,
                            SoundSpeed c, uint32_t now_us) {
  running_ = false;
  if (sched.count == 0 || sched.count > HM_CFG_SONAR_COUNT || sched.gap == 0 ||
      sched.max_together == 0 || sched.sweep_step_bam == 0 ||
      sched.sweep_min_bam > sched.sweep_max_bam) {
    return Status::Invalid;
  }
  cfg_ = sched;
  params_ = Hcsr04Params{sensor, c};
  for (uint8_t i = 0; i < HM_CFG_SONAR_COUNT; ++i) sensors_[i].init(i);
  // Largest k <= max_together dividing count with count / k >= gap: slot s fires
  // s, s + count/k, s + 2 count/k, ... whose neighbours are count/k >= gap apart.
  per_slot_ = 1;
  if (!cfg_.sweep) {
    for (uint8_t k = cfg_.max_together; k >= 2; --k) {
      if (cfg_.count % k == 0 && cfg_.count / k >= cfg_.gap) {
        per_slot_ = k;
        break;
      }
    }
  }
  slots_ = static_cast<uint8_t>(cfg_.sweep ? 1 : cfg_.count / per_slot_);
  // Visit slots with the stride coprime to their number that is nearest half of it, so that
  // consecutive slots are far apart on the ring.
  stride_ = 1;
  for (uint8_t s = 1; s < slots_; ++s) {
    const int16_t half = slots_ / 2;
    if (gcd_u8(s, slots_) == 1 && abs32(s - half) < abs32(stride_ - half)) stride_ = s;
  }
  slot_ = 0;
  active_ = 0;
  cycles_ = 0;
  dropped_ = 0;
  stray_edges_ = 0;
  q_head_ = q_count_ = 0;
  angle_bam_ = cfg_.sweep_min_bam;
  sweep_dir_ = 1;
  if (cfg_.sweep) hal::servo_set(angle_bam_);
  quiet_since_us_ = now_us - cfg_.settle_us - cfg_.servo_settle_us;  // first slot fires at once
  running_ = true;
  return Status::Ok;
}

void SonarScheduler::set_sound_speed(SoundSpeed c) {
  params_.speed = c;
}

uint8_t SonarScheduler::slot_sensor(uint8_t s, uint8_t j) const {
  return static_cast<uint8_t>((s + j * (cfg_.count / per_slot_)) % cfg_.count);
}

uint16_t SonarScheduler::glitches() const {
  uint16_t g = stray_edges_;
  for (uint8_t i = 0; i < HM_CFG_SONAR_COUNT; ++i)
    g = static_cast<uint16_t>(g + sensors_[i].glitches());
  return g;
}

void SonarScheduler::push(const SonarReading& r, int16_t bearing_bam) {
  if (q_count_ == kQueue) {
    q_head_ = static_cast<uint8_t>((q_head_ + 1) % kQueue);
    --q_count_;
    dropped_ = static_cast<uint16_t>(dropped_ + 1u);
  }
  queue_[(q_head_ + q_count_) % kQueue] = BearingReading{r, bearing_bam};
  ++q_count_;
}

bool SonarScheduler::take(BearingReading* out) {
  if (q_count_ == 0) return false;
  *out = queue_[q_head_];
  q_head_ = static_cast<uint8_t>((q_head_ + 1) % kQueue);
  --q_count_;
  return true;
}

void SonarScheduler::fire_slot(uint32_t now_us) {
  const uint8_t s = static_cast<uint8_t>((slot_ * stride_) % slots_);
  fired_angle_bam_ = angle_bam_;
  for (uint8_t j = 0; j < per_slot_; ++j) {
    if (sensors_[slot_sensor(s, j)].fire(now_us) == Status::Ok) ++active_;
  }
}

void SonarScheduler::poll(uint32_t now_us) {
  hal::SonarEdge e;
  while (hal::sonar_take_edge(&e)) {
    if (e.sensor < cfg_.count && running_) {
      sensors_[e.sensor].on_edge(e, params_);
    } else {
      stray_edges_ = static_cast<uint16_t>(stray_edges_ + 1u);
    }
  }
  if (!running_) return;
  for (uint8_t i = 0; i < cfg_.count; ++i) {
    Hcsr04& h = sensors_[i];
    h.poll(now_us, params_);
    SonarReading r;
    if (h.take(&r)) {
      const int16_t bearing = cfg_.sweep ? fired_angle_bam_
                                         : static_cast<int16_t>(static_cast<uint16_t>(
                                               static_cast<uint32_t>(i) * 65536u / cfg_.count));
      push(r, bearing);
      if (active_ > 0 && --active_ == 0) {
        quiet_since_us_ = now_us;
        if (++slot_ >= slots_) slot_ = 0;
        if (cfg_.sweep) {
          // Bounce between the limits; a pass ends at either limit.
          int32_t next = static_cast<int32_t>(angle_bam_) +
                         sweep_dir_ * static_cast<int32_t>(cfg_.sweep_step_bam);
          if (next > cfg_.sweep_max_bam || next < cfg_.sweep_min_bam) {
            sweep_dir_ = static_cast<int8_t>(-sweep_dir_);
            next = static_cast<int32_t>(angle_bam_) +
                   sweep_dir_ * static_cast<int32_t>(cfg_.sweep_step_bam);
            next = clamp<int32_t>(next, cfg_.sweep_min_bam, cfg_.sweep_max_bam);
            cycles_ = static_cast<uint16_t>(cycles_ + 1u);
          }
          angle_bam_ = static_cast<int16_t>(next);
          hal::servo_set(angle_bam_);
        } else if (slot_ == 0) {
          cycles_ = static_cast<uint16_t>(cycles_ + 1u);
        }
      }
    }
  }
  const uint32_t wait_us = static_cast<uint32_t>(
      cfg_.sweep ? max_of(cfg_.settle_us, cfg_.servo_settle_us) : cfg_.settle_us);
  if (active_ == 0 && static_cast<uint32_t>(now_us - quiet_since_us_) >= wait_us) fire_slot(now_us);
}

}  // namespace hm
