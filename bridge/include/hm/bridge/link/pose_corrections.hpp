/// @file
/// PoseCorrections: the pose-correction protocol. At a set rate (and always right after a board
/// reset, to re-register the firmware's pose) the fused pose of an odometry message is sent back
/// as a PoseCorrection valid at that message's firmware time. The firmware acknowledges it; on an
/// Ok Ack its reported poses are shifted by the difference from then on, which the bridge's
/// odometry baseline and pose history must follow.
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "hm/bridge/geometry/geometry.hpp"
#include "hm/proto/messages.hpp"

namespace hm::link {

/// A shift of the firmware's pose (its frame: m, rad).
struct PoseShift {
  double dx_m = 0.0;
  double dy_m = 0.0;
  double dtheta_rad = 0.0;
};

/// Counters of the protocol.
struct CorrectionCounters {
  uint64_t sent = 0;
  uint64_t applied = 0;   ///< Acked Ok by the firmware
  uint64_t rejected = 0;  ///< Acked with another status (snapshot expired)
};

/// One firmware's corrections. Not thread-safe.
class PoseCorrections {
 public:
  /// PoseCorrections kept awaiting their Ack.
  static constexpr size_t kMaxPending = 8;
  /// rate_hz: corrections per second of the caller's clock; 0 = only re-registrations.
  /// heading_quantum_rad: the firmware's heading quantum (one count of one wheel); a fused heading
  /// within it of the firmware's is not corrected (except when re-registering).
  PoseCorrections(double rate_hz, double heading_quantum_rad)
      : rate_hz_(rate_hz), heading_quantum_rad_(heading_quantum_rad) {}

  /// The correction to send now for odometry t (the firmware's pose) whose fused pose is fused,
  /// received at now_s; nullopt when none is due.
  std::optional<proto::PoseCorrection> due(const proto::Telemetry& t, const geo::Pose2& fused,
                                           double now_s) const;
  /// Correction c (built by due() for t) went out with sequence number seq at now_s.
  void sent(const proto::PoseCorrection& c, const proto::Telemetry& t, uint8_t seq, double now_s);
  /// An Ack of a PoseCorrection with sequence number seq: the shift the firmware applied (Ok), or
  /// nullopt (rejected, or not one of ours).
  std::optional<PoseShift> on_ack(uint8_t seq, bool ok);
  /// The firmware rebooted: pending corrections are void and the next odometry is re-registered.
  void on_board_reset();

  const CorrectionCounters& counters() const { return counters_; }

 private:
  struct Pending {
    uint8_t seq;
    PoseShift shift;
  };
  double rate_hz_;
  double heading_quantum_rad_;
  bool reregister_ = false;
  double next_s_ = 0.0;
  std::deque<Pending> pending_;
  CorrectionCounters counters_;
};

}  // namespace hm::link
