/// @file
/// Priority arbitration between behaviours (the lab's `prioritize()` scheme): each process has a
/// name, a fixed priority, an enable flag and its own left/right motor outputs; every cycle the
/// outputs of the highest-priority enabled process are copied to the motors.
///
/// Owner `Arbiter<N>` holds the process table; the algorithm `prioritize()` works on a size-free
/// view (pointer + count) so that tests can drive it with any table.
#pragma once
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "hm/core/assert.hpp"

namespace hm {

/// Full-scale motor duty: MotorCmd values lie in [-kMotorDutyMax, kMotorDutyMax].
constexpr int16_t kMotorDutyMax = 255;

/// Signed motor duty for both wheels; positive drives the wheel forward.
struct MotorCmd {
  int16_t left_duty;   ///< left wheel duty, [-kMotorDutyMax, kMotorDutyMax]
  int16_t right_duty;  ///< right wheel duty, [-kMotorDutyMax, kMotorDutyMax]
};

/// One arbitrated process (behaviour).
struct Process {
  const char* name;  ///< short name for status output, an HM_FLASH string; never null
  uint8_t
      priority;     ///< larger wins; priorities in one table are distinct (checked by Arbiter::add)
  bool enabled;     ///< false: the process does not compete
  MotorCmd output;  ///< what the process would like the motors to do
};

/// Index returned by prioritize() when no process is enabled.
constexpr uint8_t kNoProcess = 0xFF;

/// The lab's prioritize(): index of the enabled process with the highest priority in
/// @p procs[0..count), or kNoProcess when none is enabled (or count is 0). @p procs may be null
/// only when count is 0. On a winner, *@p out receives its output; otherwise *@p out = {0, 0}
/// (stop), so the motors never keep a stale command.
uint8_t prioritize(const Process* procs, uint8_t count, MotorCmd* out);

/// Fixed-capacity process table; N processes at most (N <= 254).
template <uint8_t N>
class Arbiter {
  static_assert(N > 0 && N < kNoProcess, "Arbiter capacity must be 1..254");

 public:
  /// Empties the table in place: the state of a newly constructed Arbiter, without a temporary.
  void clear() {
    memset(procs_, 0, sizeof(procs_));
    count_ = 0;
    winner_ = kNoProcess;
    motors_ = MotorCmd{0, 0};
  }

  /// Adds a disabled process with output {0,0}; returns its index (0..N-1). Adding more than N
  /// processes, a null name or a priority already in the table is a programming error (HM_ASSERT
  /// 0x0A01 / 0x0A02).
  uint8_t add(const char* name, uint8_t priority) {
    HM_ASSERT(0x0A01, count_ < N && name != nullptr);
    for (uint8_t i = 0; i < count_; ++i) HM_ASSERT(0x0A02, procs_[i].priority != priority);
    procs_[count_] = Process{name, priority, false, MotorCmd{0, 0}};
    return count_++;
  }
  /// Sets the enable flag and output of process @p id (from add()); HM_ASSERT 0x0A03 if unknown.
  void set(uint8_t id, bool enabled, MotorCmd output) {
    HM_ASSERT(0x0A03, id < count_);
    procs_[id].enabled = enabled;
    procs_[id].output = output;
  }
  /// Runs prioritize() over the table; stores and returns the winning motor command.
  MotorCmd prioritize() {
    winner_ = hm::prioritize(procs_, count_, &motors_);
    return motors_;
  }
  /// Index of the process that won the last prioritize(), kNoProcess if none (or never run).
  uint8_t winner() const { return winner_; }
  /// Motor command chosen by the last prioritize() ({0,0} before the first).
  MotorCmd motors() const { return motors_; }
  /// Process @p id (from add()); HM_ASSERT 0x0A03 if unknown.
  const Process& process(uint8_t id) const {
    HM_ASSERT(0x0A03, id < count_);
    return procs_[id];
  }
  /// Number of processes added so far.
  uint8_t count() const { return count_; }

 private:
  Process procs_[N] = {};
  uint8_t count_ = 0;
  uint8_t winner_ = kNoProcess;
  MotorCmd motors_ = {0, 0};
};

}  // namespace hm
