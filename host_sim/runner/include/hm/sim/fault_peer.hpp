// Link fault injection between the firmware and its link peer: FaultPeer corrupts the byte stream
// in each direction (dropped, flipped, duplicated and inserted bytes, bursts of garbage), counts
// what it did and watches both sides of the damage with frame decoders of its own (frames and
// strip sequence numbers the firmware sent against those that reached the peer intact, and how
// quickly the receiver found the next good frame after garbage). run_fault_mission() is a whole
// simulated mission with the bridge in-process behind a FaultPeer, optional board resets and
// bridge restarts, and periodic memory samples (the fault tests, tools/fault-table, the soak).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/proto/frame.hpp"
#include "hm/sim/firmware_target.hpp"
#include "hm/sim/rng.hpp"

namespace hm::sim {

/// Faults of one direction. Rates are probabilities per byte (0..1) and act independently.
struct FaultConfig {
  double drop_rate = 0.0;    ///< byte removed
  double flip_rate = 0.0;    ///< one random bit of the byte inverted
  double dup_rate = 0.0;     ///< byte sent twice
  double insert_rate = 0.0;  ///< a random byte inserted before this one
  double burst_rate = 0.0;   ///< a burst starts at this byte
  uint32_t burst_bytes = 0;  ///< bytes replaced by random values in each burst (0 = no bursts)
  /// Same rate for drop, flip, duplicate and insert (rate / 4 each, so @p rate is the total
  /// per-byte fault probability).
  static FaultConfig uniform(double rate);
  /// True when any fault can happen.
  bool any() const;
};

/// What FaultPeer did to one direction.
struct FaultCounters {
  uint64_t bytes_in = 0;   ///< bytes offered by the sender
  uint64_t bytes_out = 0;  ///< bytes passed to the receiver
  uint64_t dropped = 0;
  uint64_t flipped = 0;
  uint64_t duplicated = 0;
  uint64_t inserted = 0;
  uint64_t bursts = 0;
  uint64_t burst_bytes = 0;  ///< bytes replaced inside bursts
  /// Sum of the byte faults (a burst counts its bytes).
  uint64_t faults() const { return dropped + flipped + duplicated + inserted + burst_bytes; }
};

/// One direction watched before and after the faults: frames sent, frames that reached the
/// receiver intact, rejected frames and how the receiver resynchronised.
struct StreamWatch {
  uint64_t frames_sent = 0;       ///< valid frames in the clean stream
  uint64_t frames_delivered = 0;  ///< valid new frames the receiver's decoder produced
  uint64_t frames_rejected = 0;   ///< frames the receiver's decoder rejected (CRC, framing, ...)
  uint64_t garbage_runs = 0;      ///< runs of consecutive rejected frames
  uint32_t max_rejected_run = 0;  ///< longest run of rejected frames before a good one
  double resync_s_sum = 0.0;      ///< sum over runs: first rejection -> next good frame, s
  double resync_s_max = 0.0;
  /// frames_sent - frames_delivered (frames the faults cost; 0 when more arrived, e.g. a
  /// duplicate that the sequence check could not catch).
  uint64_t frames_lost() const {
    return frames_sent > frames_delivered ? frames_sent - frames_delivered : 0;
  }
  double resync_s_mean() const {
    return garbage_runs ? resync_s_sum / static_cast<double>(garbage_runs) : 0.0;
  }
};

/// A LinkPeer decorator that corrupts both directions of the firmware's UART stream. Seeded:
/// the same seed, configuration and traffic give the same faults.
class FaultPeer final : public LinkPeer {
 public:
  /// inner: the peer behind the faults (not owned; may be null = nothing listens).
  /// up: faults on firmware -> peer bytes; down: peer -> firmware. seed: any value.
  FaultPeer(LinkPeer* inner, FaultConfig up, FaultConfig down, uint64_t seed);

  void from_firmware(const uint8_t* data, size_t n, double now_s) override;
  void to_firmware(double now_s, std::vector<uint8_t>& out) override;

  /// Replaces the peer behind the faults (a restarted bridge). Bytes it gets start mid-stream.
  void set_inner(LinkPeer* inner) { inner_ = inner; }
  /// Changes the faults from now on (e.g. none for a settle period).
  void set_faults(const FaultConfig& up, const FaultConfig& down);
  /// Tells the watch that the firmware rebooted: its strip numbers restart at 0 from here, or,
  /// with @p numbering_continues (it kept its unacked strips), go on as one stream.
  void on_firmware_reset(bool numbering_continues = false);

  const FaultCounters& up() const { return up_; }
  const FaultCounters& down() const { return down_; }
  const StreamWatch& up_watch() const { return up_watch_; }
  const StreamWatch& down_watch() const { return down_watch_; }

  /// Distinct GridStrip numbers (boot, extended sequence) the firmware sent / that reached the
  /// peer intact. Boot counts the on_firmware_reset() calls that restarted the numbering.
  const std::set<std::pair<uint32_t, int64_t>>& strips_sent() const { return strips_sent_; }
  const std::set<std::pair<uint32_t, int64_t>>& strips_delivered() const {
    return strips_delivered_;
  }
  /// Strips sent but never delivered intact.
  std::vector<std::pair<uint32_t, int64_t>> strips_never_delivered() const;
  /// Strip numbers the firmware skipped: per boot, numbers from 0 to the highest sent that it
  /// never sent (strips dropped from its queue before their first transmission).
  std::vector<std::pair<uint32_t, int64_t>> strips_never_sent() const;

 private:
  /// Per direction: a decoder over the clean stream and one over the damaged stream.
  struct Tap {
    proto::FrameDecoder<proto::kDefaultDecoderBytes, uint32_t> clean;
    proto::FrameDecoder<proto::kDefaultDecoderBytes, uint32_t> dirty;
    uint32_t rejected_run = 0;
    double run_start_s = 0.0;
  };
  /// Strip-number extension per boot (the firmware's 16-bit counter, widened).
  struct SeqExt {
    bool have = false;
    int64_t high = 0;
    int64_t extend(uint16_t raw);
  };

  void corrupt(const FaultConfig& cfg, FaultCounters& c, const uint8_t* data, size_t n,
               std::vector<uint8_t>& out);
  void watch_clean(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, bool strips);
  void watch_dirty(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, double now_s,
                   bool strips);

  LinkPeer* inner_;
  FaultConfig up_cfg_, down_cfg_;
  Rng rng_;
  FaultCounters up_, down_;
  StreamWatch up_watch_, down_watch_;
  Tap up_tap_, down_tap_;
  uint32_t burst_left_up_ = 0, burst_left_down_ = 0;
  uint32_t boot_ = 0;
  SeqExt sent_ext_, delivered_ext_;
  std::set<std::pair<uint32_t, int64_t>> strips_sent_;
  std::set<std::pair<uint32_t, int64_t>> strips_delivered_;
  std::vector<uint8_t> scratch_;
};

/// One mission with the in-process bridge behind a FaultPeer.
struct FaultMission {
  std::string world_path;          ///< world YAML
  std::string robot = "thesis";    ///< preset name or YAML path
  uint64_t seed = 1;               ///< robot and fault seed (faults use a stream derived from it)
  double sim_s = 90.0;             ///< mission length, simulated s (the run never goes past it)
  double settle_s = 10.0;          ///< at the end: faults off for this long before the checks
  FaultConfig up, down;            ///< faults during the mission (before the settle period)
  std::vector<double> reset_at_s;  ///< firmware resets at these simulated times
  /// Link cuts [start, end) in simulated s: every byte either way is dropped (strips evicted then
  /// are neither delivered nor acked, so they queue up), e.g. just before a reset.
  std::vector<std::pair<double, double>> link_cuts_s;
  bool reset_watchdog = true;               ///< reset cause: watchdog (else power-on)
  std::vector<double> bridge_restart_at_s;  ///< bridge replaced by a fresh one at these times
  double sample_period_s = 0.0;             ///< memory sample period, simulated s (0 = none)
  double trajectory_period_s = 1.0;         ///< the loop's trajectory sample period (memory)
};

/// Memory and progress figures at one time.
struct MemorySample {
  double t_s = 0.0;
  long rss_kb = 0;               ///< this process's resident set (/proc/self/statm)
  size_t bridge_trajectory = 0;  ///< BridgeCore::trajectory().size()
  int64_t map_cells = 0;         ///< GlobalMap width * height
  double coverage = 0.0;         ///< map coverage of the world's truth
  uint64_t strips_applied = 0;
  size_t board_triggers = 0;  ///< SimBoard::triggers().size() (the simulated board's log)
};

/// Result of run_fault_mission().
struct FaultRunResult {
  std::string stop_reason;  ///< Runner's stop reason name
  double sim_s = 0.0;
  double wall_s = 0.0;
  bool exploration_done = false;
  double coverage = 0.0, accuracy = 0.0;  ///< of the final bridge's map (mapping::score_map)
  FaultCounters up, down;
  StreamWatch up_watch, down_watch;
  size_t strips_sent = 0;       ///< distinct, per the clean-stream watch
  size_t strips_delivered = 0;  ///< distinct, intact at the bridge
  size_t strips_never_delivered = 0;
  size_t strips_never_sent = 0;  ///< evicted strips the firmware dropped unsent (lost cells)
  std::vector<std::pair<uint32_t, int64_t>> unsent;  ///< their (boot, strip number)
  /// Strips sent and not yet delivered intact when a board reset came (boot, strip number).
  std::vector<std::pair<uint32_t, int64_t>> in_flight_at_reset;
  /// Strips in the firmware's queue (not yet acked) when a board reset came, summed over resets:
  /// a watchdog reset keeps and resends them, a power-on reset loses them.
  size_t queued_at_reset = 0;
  /// Strips never delivered that were not in flight at a reset (must be none).
  size_t lost_not_in_flight = 0;
  uint64_t bridges = 1;                      ///< bridge instances (1 + restarts)
  nlohmann::ordered_json bridge;             ///< final BridgeCore::report_json()
  nlohmann::ordered_json firmware;           ///< firmware status counters at the end
  uint64_t bridge_hellos_total = 0;          ///< Hellos accepted summed over every bridge instance
  uint64_t bridge_strips_applied_total = 0;  ///< strips_applied summed over every bridge instance
  uint16_t loop_overruns = 0;                ///< firmware scheduler overruns (summed over boots)
  std::vector<MemorySample> samples;
};

/// Runs @p m: world and robot loaded (drive adapted to the firmware), the bridge in-process with
/// the firmware's cell size and frontier exploration, the simulated IMU fed to it, faults in
/// both directions until sim_s - settle_s, then none. Never longer than m.sim_s of simulated
/// time. Throws SimError for a bad world or robot.
FaultRunResult run_fault_mission(const FaultMission& m);

}  // namespace hm::sim
