/// @file
/// Pose-correction timing and acknowledgement (pose_corrections.hpp).
#include "hm/bridge/link/pose_corrections.hpp"

#include <cmath>

namespace hm::link {

std::optional<proto::PoseCorrection> PoseCorrections::due(const proto::Telemetry& t,
                                                          const geo::Pose2& fused,
                                                          double now_s) const {
  const bool periodic = rate_hz_ > 0.0 && now_s >= next_s_;
  if (!reregister_ && !periodic) return std::nullopt;
  proto::PoseCorrection c;
  c.time_ms = t.time_ms;
  c.x_mm = geo::mm_of_m(fused.x_m);
  c.y_mm = geo::mm_of_m(fused.y_m);
  c.heading_bam = geo::bam_of_rad(fused.theta_rad);
  // The firmware's heading flickers by about a count of one wheel as its encoders tick; a
  // difference within that is its quantisation, not an error. Correcting it would only re-seed the
  // flicker, and every heading correction misplaces the firmware's motion since the snapshot by
  // its angle (the firmware shifts that motion, it does not turn it). The fused pose does not need
  // it: the bridge places the firmware's motion with its own heading.
  if (!reregister_ && std::fabs(geo::wrap_rad(fused.theta_rad - geo::rad_of_bam(t.heading_bam))) <=
                          heading_quantum_rad_) {
    c.heading_bam = t.heading_bam;
  }
  return c;
}

void PoseCorrections::sent(const proto::PoseCorrection& c, const proto::Telemetry& t, uint8_t seq,
                           double now_s) {
  pending_.push_back(Pending{
      seq,
      PoseShift{c.x_mm / 1000.0 - t.x_mm / 1000.0, c.y_mm / 1000.0 - t.y_mm / 1000.0,
                geo::wrap_rad(geo::rad_of_bam(c.heading_bam) - geo::rad_of_bam(t.heading_bam))}});
  while (pending_.size() > kMaxPending) pending_.pop_front();
  ++counters_.sent;
  reregister_ = false;
  if (rate_hz_ > 0.0) next_s_ = now_s + 1.0 / rate_hz_;
}

std::optional<PoseShift> PoseCorrections::on_ack(uint8_t seq, bool ok) {
  for (auto it = pending_.begin(); it != pending_.end(); ++it) {
    if (it->seq != seq) continue;
    const PoseShift shift = it->shift;
    pending_.erase(it);
    if (!ok) {
      ++counters_.rejected;
      return std::nullopt;
    }
    ++counters_.applied;
    return shift;
  }
  return std::nullopt;
}

void PoseCorrections::on_board_reset() {
  pending_.clear();
  reregister_ = true;
  next_s_ = 0.0;
}

}  // namespace hm::link
