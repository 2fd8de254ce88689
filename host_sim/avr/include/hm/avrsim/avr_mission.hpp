// The real AVR firmware image (handymap-fw.elf of the Arduino Mega 2560 on an ATmega2560, or of
// the Uno on an ATmega328P) running cycle by cycle in Debian's libsimavr, wired to the same plant
// (sim::Plant: robot, world, sampling schedules, UART pacing) as the native runner, through the
// board's pin map (PinMap in avr_mission.cpp, from mcu/boards/BOARD/pins.hpp):
//   - HC-SR04s: trigger pins watched (Mega PA0..7, Uno PB0/2/3); the falling edge of a >= 10 us
//     pulse fires that sonar in the world model (at the servo's angle on the Uno) and drives its
//     echo pin (Mega PB0..7, Uno PC3..5) high for the flight time;
//   - encoders: the simulated wheels' edges toggle the encoder inputs at their cycle (Mega:
//     quadrature on INT0..3, PD0..3; Uno: one channel per wheel on PD2 / PD3, pin change);
//   - motors: the PWM duty (Mega Timer4 OCR4A/B, Uno Timer0 OCR0A/B) and the direction pins (Mega
//     PC7/PC6, Uno PB4/PB5) drive the wheels; the sweep servo's OCR (Mega OCR5A, Uno OCR1A);
//   - light / ground sensors (robots that have them): ADC0..ADC2 (millivolts at AVcc = 5 V);
//   - USART0: bytes to and from a sim::LinkPeer (BridgeCore in-process, a pty, ...), paced at the
//     wire rate; every frame the firmware sends is also decoded here (FirmwareTraffic).
// Simulated time is the CPU's cycle count at 16 MHz; the world is stepped every step_us.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"
#include "hm/sim/firmware_target.hpp"
#include "hm/sim/plant.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/uart_wire.hpp"
#include "hm/sim/world.hpp"

struct avr_t;
struct avr_irq_t;

namespace hm::avrsim {

/// Hardware faults wired into the simulated board, for the board check (handymap-bridge --check)
/// to find: the firmware is the same, the pins it sees are not.
struct WiringFaults {
  uint32_t unplugged_sonars = 0;              ///< bit i: sonar i's ECHO never rises
  bool encoder_reversed[2] = {false, false};  ///< [0] left, [1] right: channels A and B swapped
  bool motor_reversed[2] = {false, false};    ///< the motor's two leads swapped
  /// True when no fault is set.
  bool none() const {
    return unplugged_sonars == 0 && !encoder_reversed[0] && !encoder_reversed[1] &&
           !motor_reversed[0] && !motor_reversed[1];
  }
};

/// Parses a comma-separated list of "sonarN-unplugged" (N 0..7), "left-encoder-reversed",
/// "right-encoder-reversed", "left-motor-reversed", "right-motor-reversed" into @p out. Returns ""
/// or why the list is bad (an unknown entry, N out of range).
std::string parse_wiring_faults(const std::string& list, WiringFaults* out);

/// A board's pin map in data-space addresses (avr_mission.cpp: the Mega's and the Uno's).
struct PinMap;

/// Harness settings.
struct AvrSimOptions {
  std::string elf_path;  ///< firmware image (must keep its symbol table)
  /// simavr core name; also picks the board's pin map: atmega2560 (Mega), atmega328p (Uno).
  std::string mcu = "atmega2560";
  uint32_t f_cpu_hz = 16000000;  ///< CPU clock, Hz
  uint64_t seed = 1;             ///< seeds every random stream of the simulated robot
  uint32_t step_us = 1000;       ///< world physics / UART / peer period, us (100..10000)
  uint32_t echo_rise_delay_us = sim::kEchoRiseDelayUs;  ///< trigger fall -> echo rise
  WiringFaults faults;  ///< hardware faults of the simulated board (none by default)
};

/// What the harness decoded from the firmware's UART output (independently of the peer).
struct FirmwareTraffic {
  uint64_t bytes = 0;
  uint64_t frames = 0;           ///< valid frames
  uint64_t rejected_frames = 0;  ///< CRC, framing, version or type errors
  uint64_t decode_errors = 0;    ///< valid frame whose payload did not decode
  uint64_t by_type[64] = {};     ///< valid frames per MsgType value
  uint64_t hellos = 0;
  bool hello_valid = false;  ///< last Hello: protocol version and schema hash match this build
  proto::Hello hello{};      ///< last Hello
  uint64_t telemetry = 0;
  bool has_telemetry = false;
  proto::Telemetry last_telemetry{};
  uint64_t sonar_readings = 0;  ///< readings in SonarScan frames
  uint64_t sonar_ok = 0;        ///< ... with status Ok
  uint64_t sonar_in_range = 0;  ///< ... Ok and within the HC-SR04's 20..4000 mm
  uint64_t sonar_matched = 0;   ///< ... Ok and within 3 % + 15 mm of a range the harness injected
  uint16_t sonar_min_mm = 0xFFFF, sonar_max_mm = 0;
  uint64_t status_logs = 0;
  uint16_t min_free_stack_bytes = 0xFFFF;  ///< smallest StatusLog::free_stack_bytes
  uint16_t loop_overruns = 0;              ///< last StatusLog::loop_overruns
  uint16_t worst_tick_us = 0;              ///< largest StatusLog::worst_tick_us
  uint64_t assert_events = 0;              ///< StatusLog AssertFailed events
};

/// Pin-level counters of the harness.
struct PinCounters {
  uint64_t triggers = 0;        ///< trigger pulses >= 10 us answered
  uint64_t short_triggers = 0;  ///< falling edges after < 10 us high (ignored, as the HC-SR04 does)
  uint64_t busy_triggers = 0;   ///< pulses while that sensor's echo was still pending (ignored)
  uint64_t echoes = 0;          ///< echo pulses for a real echo
  uint64_t timeouts = 0;        ///< timeout-width pulses (no echo)
  uint64_t encoder_edges = 0;   ///< encoder pin transitions driven
  uint64_t uart_bytes_up = 0;   ///< firmware -> peer
  uint64_t uart_bytes_down = 0;  ///< peer -> firmware (delivered to the USART)
};

/// Latency from an echo pin change to the entry of the firmware's echo interrupt (PCINT0_vect):
/// the error of the edge time stamp the firmware takes there.
struct IsrLatency {
  uint64_t echo_isr_entries = 0;         ///< ISR entries that served a pending echo edge
  uint64_t echo_latency_sum_cycles = 0;  ///< sum over those entries (first pending edge)
  uint64_t echo_latency_max_cycles = 0;
  uint64_t echo_latency_over_100us = 0;  ///< entries more than 100 us after the edge
};

/// The emulated MCU in the simulated world, a firmware target of the run pipeline. One
/// instance per process at a time is not required (simavr keeps no globals the harness uses), but
/// each owns a simavr core of ~300 KB.
class AvrMission final : public sim::FirmwareTarget {
 public:
  /// Loads opt.elf_path into a fresh simavr core and places the robot at the world's start pose.
  /// Throws std::runtime_error naming the problem: unreadable ELF or no symbols, unknown MCU,
  /// the world has no start pose, the robot does not fit this firmware (sim::
  /// firmware_compatibility), start pose in a wall. world and robot must outlive the mission.
  AvrMission(const sim::World& world, const sim::RobotConfig& robot, const AvrSimOptions& opt);
  ~AvrMission() override;
  AvrMission(const AvrMission&) = delete;
  AvrMission& operator=(const AvrMission&) = delete;

  /// Connects USART0 to @p peer (not owned; null = nothing listens, firmware output is dropped).
  void set_peer(sim::LinkPeer* peer) override { peer_ = peer; }
  /// IMU sample sink, called at the robot's IMU rates (none when the robot has no IMU).
  void set_imu_sink(std::function<void(const sim::ImuRecord&)> f) override {
    imu_sink_ = std::move(f);
  }
  /// The image records no inputs log: no effect.
  void set_run_meta(const std::string&, const std::string&) override {}
  const sim::SensorLog* recorded_log() const override { return nullptr; }

  /// Runs step_us of simulated time: world physics, then the CPU cycle by cycle with the pin
  /// events of that interval, then the UART exchange with the peer. Returns false (and does
  /// nothing more) once the CPU has crashed or stopped (CpuStopped, see cpu_error()) or the run
  /// was finished.
  bool step() override;
  void finish(sim::StopReason why) override;
  sim::StopReason stop_reason() const override { return reason_; }
  /// cpu_error() for CpuStopped.
  std::string stop_detail() const override { return cpu_error_; }

  /// Simulated time, us (CPU cycles / f_cpu).
  uint64_t now_us() const override { return now_us_; }
  /// CPU cycles executed.
  uint64_t cycles() const;
  /// "" while the CPU runs; else why simavr stopped it (crash, sleep with interrupts off).
  const std::string& cpu_error() const { return cpu_error_; }
  /// Times the firmware started (reached its stack-painting .init1 code); 1 after a clean boot.
  uint32_t boots() const { return boots_; }
  /// Boots after a watchdog reset (MCUSR.WDRF set at .init1).
  uint32_t watchdog_resets() const { return watchdog_resets_; }
  /// Resets the CPU as its watchdog would at simulated time @p at_us (first step at or after
  /// it): simavr's avr_reset (I/O registers and peripherals, SRAM kept) with MCUSR.WDRF set, so
  /// the firmware boots as after a watchdog timeout and finds its .noinit RAM as it left it.
  void schedule_watchdog_reset(uint64_t at_us) { watchdog_reset_at_us_ = at_us; }

  /// RAM layout from the ELF: static data (.data + .bss + .noinit, __data_start.._end), the
  /// painted region (_end..__stack) and the whole SRAM.
  uint32_t static_ram_bytes() const { return end_addr_ - data_start_addr_; }
  uint32_t painted_bytes() const { return stack_top_addr_ + 1 - end_addr_; }
  uint32_t ram_bytes() const { return stack_top_addr_ + 1 - data_start_addr_; }
  /// True when the region above _end held the paint pattern after boot (false: no painting).
  bool stack_painted() const { return stack_painted_; }
  /// Deepest stack seen so far, bytes from __stack down to the lowest overwritten paint byte (over
  /// all boots). 0 before the first step.
  uint32_t stack_high_water_bytes() const;

  /// The simulated robot (true pose, encoders, collisions, distance); never null.
  const sim::SimRobot* robot() const override { return &plant_.robot(); }
  const sim::MapFrame& frame() const override { return plant_.frame(); }
  /// The pose of the firmware's last Telemetry frame (zero before the first), map frame.
  sim::Pose2 firmware_pose() const override;
  const FirmwareTraffic& traffic() const { return traffic_; }
  const PinCounters& pins() const { return pins_; }
  const IsrLatency& isr_latency() const { return isr_; }

  /// "elf", "mcu", "f_cpu_hz", "avr_cycles", "emulated_mhz" and the "avr" section (Hello, frames,
  /// sonar pins and readings, encoders, boots, stack, UART).
  void add_report(nlohmann::ordered_json& rep, double wall_s) const override;
  /// ", X MHz emulated, N frames".
  std::string progress_note(double wall_s) const override;
  /// "; X MHz emulated, stack high-water N B of M B painted".
  std::string summary_note(double wall_s) const override;

 private:
  enum class EventKind : uint8_t { EchoRise, EchoFall, EncoderPin };
  struct Event {
    uint64_t cycle;
    uint64_t order;  // FIFO among equal cycles
    EventKind kind;
    uint8_t index;  // sensor, or encoder input (wheel * 2 + channel)
    uint8_t level;
    bool operator>(const Event& o) const {
      return cycle != o.cycle ? cycle > o.cycle : order > o.order;
    }
  };
  struct Injected {
    uint64_t t_us;
    uint32_t range_mm;
  };
  struct SonarPin {
    AvrMission* self = nullptr;
    uint8_t index = 0;
    bool trig_high = false;
    uint64_t trig_rise_cycle = 0;
    uint64_t busy_until_cycle = 0;
    std::deque<Injected> recent;  // last injected echoes (for sonar_matched)
  };

  static void on_trigger_irq(avr_irq_t* irq, uint32_t value, void* param);
  static void on_uart_out_irq(avr_irq_t* irq, uint32_t value, void* param);
  static void on_uart_xoff_irq(avr_irq_t* irq, uint32_t value, void* param);
  static void on_uart_xon_irq(avr_irq_t* irq, uint32_t value, void* param);
  void trigger_edge(SonarPin& s, bool high);
  void schedule(uint64_t cycle, EventKind kind, uint8_t index, uint8_t level);
  void apply(const Event& e);
  void run_cpu_until(uint64_t end_cycle);
  void on_boot();
  void step_world();
  void exchange_uart();
  void tap(const uint8_t* data, size_t n);
  uint32_t scan_stack() const;
  uint64_t us_to_cycles(uint64_t us) const;

  AvrSimOptions opt_;
  const PinMap* pins_map_;  // the board's pins (avr_mission.cpp)
  sim::Plant plant_;
  sim::UartWire wire_;
  avr_t* avr_ = nullptr;
  std::vector<SonarPin> sonars_;
  avr_irq_t* echo_irq_[8] = {};
  avr_irq_t* enc_irq_[4] = {};
  avr_irq_t* adc_irq_[3] = {};
  avr_irq_t* uart_in_irq_ = nullptr;
  bool uart_xoff_ = false;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> events_;
  uint64_t event_order_ = 0;

  uint32_t data_start_addr_ = 0, end_addr_ = 0, stack_top_addr_ = 0;
  uint32_t paint_pc_ = 0xFFFFFFFFu;
  uint32_t echo_isr_pc_ = 0xFFFFFFFFu;
  uint64_t echo_pending_cycle_ = 0;  // first echo edge not yet seen by the ISR (0 = none)
  bool stack_painted_ = false;
  uint32_t stack_max_prev_boots_ = 0;
  uint32_t boots_ = 0, watchdog_resets_ = 0;
  std::string cpu_error_;

  uint64_t now_us_ = 0;
  uint64_t watchdog_reset_at_us_ = UINT64_MAX;  ///< schedule_watchdog_reset (UINT64_MAX: none)
  sim::StopReason reason_ = sim::StopReason::MaxTime;
  bool over_ = false;
  std::vector<uint8_t> up_bytes_;
  sim::LinkPeer* peer_ = nullptr;
  std::function<void(const sim::ImuRecord&)> imu_sink_;

  proto::FrameDecoder<proto::kDefaultDecoderBytes, uint32_t> decoder_;
  FirmwareTraffic traffic_;
  PinCounters pins_;
  IsrLatency isr_;
};

}  // namespace hm::avrsim
