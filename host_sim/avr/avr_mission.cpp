// The firmware image in simavr, wired to the simulated world (see avr_mission.hpp).
#include "hm/avrsim/avr_mission.hpp"

#include "avr_pins.hpp"

#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hm/avrsim/elf_symbols.hpp"
#include "hm/proto/codec.hpp"
#include "hm/sim/runner.hpp"
#include "hm/status.hpp"

namespace hm::avrsim {

namespace {

using geo::kPi;

// Data-space addresses the harness reads (the firmware headers include <avr/io.h>, so the
// values are repeated here).
constexpr uint32_t kDataOffset = 0x800000;  // AVR data addresses in the ELF
constexpr uint16_t kAddrMcusr = 0x54;       // both MCUs
constexpr uint8_t kMcusrWdrf = 0x08;
constexpr double kMotorDutyMax = 255.0;  // hal::kMotorDutyMax
constexpr uint32_t kTriggerMinUs = 10;
constexpr uint8_t kPaint = 0xC5;  // mcu/ports/avr/system.cpp hm_paint_stack()
constexpr uint32_t kAvccMv = 5000;

/// The world's start pose, after checking that the harness can run @p robot there.
const sim::Pose2& checked_start(const sim::World& world, const sim::RobotConfig& robot,
                                const AvrSimOptions& opt) {
  if (opt.step_us < 100 || opt.step_us > 10000)
    throw std::runtime_error("step_us must be 100..10000");
  if (!world.start())
    throw std::runtime_error(world.source_path() + ": the world has no start pose");
  const std::string why = sim::firmware_compatibility(robot);
  if (!why.empty()) throw std::runtime_error(why);
  const PinMap& pins = pin_map_of(opt.mcu);
  if (robot.sonars.size() > static_cast<size_t>(pins.max_sonars)) {
    throw std::runtime_error(std::string("the ") + pins.board + " pin map wires at most " +
                             std::to_string(pins.max_sonars) + " sonars");
  }
  return *world.start();
}

}  // namespace

AvrMission::AvrMission(const sim::World& world, const sim::RobotConfig& robot,
                       const AvrSimOptions& opt)
    : opt_(opt),
      pins_map_(&pin_map_of(opt.mcu)),
      plant_(world, robot, checked_start(world, robot, opt), opt.seed),
      wire_(opt.step_us) {
  const ElfSymbols syms(opt_.elf_path);
  // Data symbols carry the 0x800000 offset; the linker's absolute __stack may not.
  auto data_addr = [&](const char* name) {
    const uint32_t v = syms.at(name);
    return v >= kDataOffset ? v - kDataOffset : v;
  };
  data_start_addr_ = data_addr("__data_start");
  end_addr_ = data_addr("_end");
  stack_top_addr_ = data_addr("__stack");
  if (const auto p = syms.find("hm_paint_stack")) paint_pc_ = *p;
  if (const auto p = syms.find(pins_map_->echo_vector)) echo_isr_pc_ = *p;
  if (end_addr_ > stack_top_addr_)
    throw std::runtime_error(opt_.elf_path + ": static RAM beyond the stack top");

  auto fw = std::make_unique<elf_firmware_t>();
  if (elf_read_firmware(opt_.elf_path.c_str(), fw.get()) != 0) {
    throw std::runtime_error(opt_.elf_path + ": simavr cannot read the firmware");
  }
  avr_ = avr_make_mcu_by_name(opt_.mcu.c_str());
  if (avr_ == nullptr) throw std::runtime_error("simavr has no MCU named " + opt_.mcu);
  avr_init(avr_);
  avr_->log = LOG_ERROR;  // after avr_init, which sets its own default
  avr_->frequency = opt_.f_cpu_hz;
  avr_->vcc = avr_->avcc = avr_->aref = kAvccMv;
  avr_load_firmware(avr_, fw.get());
  avr_->frequency = opt_.f_cpu_hz;  // the image may carry no .mmcu section

  // USART0: no console echo, no host sleeping while the firmware polls.
  uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          &AvrMission::on_uart_out_irq, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                          &AvrMission::on_uart_xoff_irq, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                          &AvrMission::on_uart_xon_irq, this);
  uart_in_irq_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);

  sonars_.resize(plant_.robot().sonars.size());
  for (size_t i = 0; i < sonars_.size(); ++i) {
    sonars_[i].self = this;
    sonars_[i].index = static_cast<uint8_t>(i);
    avr_irq_register_notify(
        avr_io_getirq(avr_, static_cast<uint32_t>(AVR_IOCTL_IOPORT_GETIRQ(pins_map_->trig_port)),
                      pins_map_->trig_bit[i]),
        &AvrMission::on_trigger_irq, &sonars_[i]);
    echo_irq_[i] =
        avr_io_getirq(avr_, static_cast<uint32_t>(AVR_IOCTL_IOPORT_GETIRQ(pins_map_->echo_port)),
                      static_cast<int>(pins_map_->echo_first_bit + i));
  }
  for (int w = 0; w < 2; ++w) {
    for (int ch = 0; ch < 2; ++ch)
      enc_irq_[w * 2 + ch] =
          avr_io_getirq(avr_, static_cast<uint32_t>(AVR_IOCTL_IOPORT_GETIRQ(pins_map_->enc_port)),
                        pins_map_->enc_bit[w][ch]);
  }
  for (int c = 0; c < 3; ++c)
    adc_irq_[c] = avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + c);
  if (uart_in_irq_ == nullptr || enc_irq_[0] == nullptr || adc_irq_[0] == nullptr) {
    throw std::runtime_error("simavr's " + opt_.mcu + " lacks USART0, port D or the ADC");
  }
  // Encoder inputs start at the wheels' current levels.
  for (uint8_t w = 0; w < 2; ++w) {
    for (uint8_t ch = 0; ch < 2; ++ch)
      avr_raise_irq(enc_irq_[encoder_input(*pins_map_, w, ch, opt_.faults)],
                    plant_.robot().body.encoder_level(w, ch));
  }
}

AvrMission::~AvrMission() {
  if (avr_ != nullptr) {
    avr_terminate(avr_);
    std::free(avr_);
  }
}

uint64_t AvrMission::cycles() const {
  return avr_->cycle;
}

uint64_t AvrMission::us_to_cycles(uint64_t us) const {
  return us * opt_.f_cpu_hz / 1000000u;
}

sim::Pose2 AvrMission::firmware_pose() const {
  if (!traffic_.has_telemetry) return sim::Pose2{};
  const proto::Telemetry& m = traffic_.last_telemetry;
  return geo::pose_of_mm_bam(m.x_mm, m.y_mm, m.heading_bam);
}

void AvrMission::on_trigger_irq(avr_irq_t*, uint32_t value, void* param) {
  SonarPin& s = *static_cast<SonarPin*>(param);
  s.self->trigger_edge(s, value != 0);
}

void AvrMission::on_uart_out_irq(avr_irq_t*, uint32_t value, void* param) {
  static_cast<AvrMission*>(param)->up_bytes_.push_back(static_cast<uint8_t>(value));
}

void AvrMission::on_uart_xoff_irq(avr_irq_t*, uint32_t, void* param) {
  static_cast<AvrMission*>(param)->uart_xoff_ = true;
}

void AvrMission::on_uart_xon_irq(avr_irq_t*, uint32_t, void* param) {
  static_cast<AvrMission*>(param)->uart_xoff_ = false;
}

void AvrMission::trigger_edge(SonarPin& s, bool high) {
  if (high == s.trig_high) return;  // a PORTA write that left this bit alone
  s.trig_high = high;
  const uint64_t now = avr_->cycle;
  if (high) {
    s.trig_rise_cycle = now;
    return;
  }
  if (now - s.trig_rise_cycle < us_to_cycles(kTriggerMinUs)) {
    ++pins_.short_triggers;
    return;
  }
  if (now < s.busy_until_cycle) {
    ++pins_.busy_triggers;
    return;
  }
  ++pins_.triggers;
  if ((opt_.faults.unplugged_sonars >> s.index) & 1u) return;  // nothing answers on ECHO
  const uint64_t t_us = now * 1000000u / opt_.f_cpu_hz;
  const sim::SonarReading r = plant_.fire_sonar(s.index, t_us);
  const uint64_t rise = now + us_to_cycles(opt_.echo_rise_delay_us);
  const uint64_t fall = rise + us_to_cycles(r.echo_us);
  schedule(rise, EventKind::EchoRise, s.index, 1);
  schedule(fall, EventKind::EchoFall, s.index, 0);
  s.busy_until_cycle = fall;
  if (r.echo) {
    ++pins_.echoes;
    s.recent.push_back(Injected{t_us, static_cast<uint32_t>(std::lround(r.range_m * 1000.0))});
    if (s.recent.size() > 8) s.recent.pop_front();
  } else {
    ++pins_.timeouts;
  }
}

void AvrMission::schedule(uint64_t cycle, EventKind kind, uint8_t index, uint8_t level) {
  events_.push(Event{cycle, event_order_++, kind, index, level});
}

void AvrMission::apply(const Event& e) {
  switch (e.kind) {
    case EventKind::EchoRise:
    case EventKind::EchoFall:
      avr_raise_irq(echo_irq_[e.index], e.level);
      if (echo_pending_cycle_ == 0) echo_pending_cycle_ = avr_->cycle;
      break;
    case EventKind::EncoderPin:
      avr_raise_irq(enc_irq_[e.index], e.level);
      ++pins_.encoder_edges;
      break;
  }
}

void AvrMission::on_boot() {
  ++boots_;
  if (boots_ > 1) {
    stack_max_prev_boots_ = std::max(stack_max_prev_boots_, scan_stack());
    if ((avr_->data[kAddrMcusr] & kMcusrWdrf) != 0) ++watchdog_resets_;
  }
}

void AvrMission::run_cpu_until(uint64_t end_cycle) {
  while (avr_->cycle < end_cycle && cpu_error_.empty()) {
    const uint64_t next = events_.empty() ? end_cycle : std::min(end_cycle, events_.top().cycle);
    while (avr_->cycle < next) {
      const int state = avr_run(avr_);
      if (avr_->pc == paint_pc_) on_boot();
      if (avr_->pc == echo_isr_pc_ && echo_pending_cycle_ != 0) {
        const uint64_t lat = avr_->cycle - echo_pending_cycle_;
        echo_pending_cycle_ = 0;
        ++isr_.echo_isr_entries;
        isr_.echo_latency_sum_cycles += lat;
        isr_.echo_latency_max_cycles = std::max(isr_.echo_latency_max_cycles, lat);
        if (lat > us_to_cycles(100)) ++isr_.echo_latency_over_100us;
      }
      if (state == cpu_Done || state == cpu_Crashed) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), "simavr stopped the CPU (%s) at pc 0x%05x, cycle %llu",
                      state == cpu_Done ? "sleep with interrupts off, or done" : "crashed",
                      static_cast<unsigned>(avr_->pc),
                      static_cast<unsigned long long>(avr_->cycle));
        cpu_error_ = buf;
        return;
      }
    }
    while (!events_.empty() && events_.top().cycle <= avr_->cycle) {
      apply(events_.top());
      events_.pop();
    }
  }
}

void AvrMission::step_world() {
  const uint8_t* d = avr_->data;
  const PinMap& pm = *pins_map_;
  const bool fwd_l = (d[pm.dir_port] & pm.dir_mask[0]) != 0;
  const bool fwd_r = (d[pm.dir_port] & pm.dir_mask[1]) != 0;
  const double mag_l =
      (d[pm.pwm_tccr] & pm.pwm_com[0]) != 0 ? d[pm.pwm_ocr[0]] / kMotorDutyMax : 0.0;
  const double mag_r =
      (d[pm.pwm_tccr] & pm.pwm_com[1]) != 0 ? d[pm.pwm_ocr[1]] / kMotorDutyMax : 0.0;
  const int32_t servo_ticks = d[pm.servo_ocr] | (d[pm.servo_ocr + 1] << 8);
  // The physics runs one step ahead of the CPU: the edges of [now, now + step) are queued at
  // their own cycles, then the CPU executes that interval.
  // A reversed motor (faults.motor_reversed) turns its wheel against the direction pin.
  const bool l_fwd = fwd_l != opt_.faults.motor_reversed[0];
  const bool r_fwd = fwd_r != opt_.faults.motor_reversed[1];
  plant_.drive(sim::DriveCommand{l_fwd ? mag_l : -mag_l, r_fwd ? mag_r : -mag_r,
                                 (servo_ticks - 3000) * (kPi / 2.0) / 1000.0},
               opt_.step_us);
  for (const sim::EncoderEdge& e : plant_.robot().body.take_edges()) {
    schedule(us_to_cycles(e.t_us), EventKind::EncoderPin,
             encoder_input(*pins_map_, e.wheel, e.channel, opt_.faults), e.level);
  }
  sim::FloorAdc adc;
  if (plant_.sample_floor(now_us_, adc)) {
    for (int c = 0; c < 3; ++c)
      avr_raise_irq(adc_irq_[c], static_cast<uint32_t>(adc.counts[c]) * kAvccMv / 1023u);
  }
  sim::ImuRecord r;
  if (plant_.sample_imu(now_us_, r) && imu_sink_) imu_sink_(r);
}

void AvrMission::exchange_uart() {
  const double t_s = now_s();
  if (!up_bytes_.empty()) {
    pins_.uart_bytes_up += up_bytes_.size();
    tap(up_bytes_.data(), up_bytes_.size());
    if (peer_ != nullptr) peer_->from_firmware(up_bytes_.data(), up_bytes_.size(), t_s);
    up_bytes_.clear();
  }
  if (peer_ != nullptr) peer_->to_firmware(t_s, wire_.down_queue());
  // Downstream at the wire rate, and never into a full USART input FIFO.
  wire_.earn_step();
  while (!uart_xoff_ && wire_.take_down(1) == 1) {
    avr_raise_irq(uart_in_irq_, *wire_.down_front());
    wire_.pop_down(1);
    ++pins_.uart_bytes_down;
  }
}

uint32_t AvrMission::scan_stack() const {
  uint32_t a = end_addr_;
  while (a <= stack_top_addr_ && avr_->data[a] == kPaint) ++a;
  return stack_top_addr_ + 1 - a;
}

uint32_t AvrMission::stack_high_water_bytes() const {
  if (boots_ == 0 || !stack_painted_) return 0;
  return std::max(stack_max_prev_boots_, scan_stack());
}

bool AvrMission::step() {
  if (over_) return false;
  if (now_us_ >= watchdog_reset_at_us_) {
    watchdog_reset_at_us_ = UINT64_MAX;
    const uint64_t cycle = avr_->cycle;
    avr_reset(avr_);
    avr_->cycle = cycle;  // the harness's clock is the cycle count: it goes on across the reset
    avr_->data[kAddrMcusr] = static_cast<uint8_t>(avr_->data[kAddrMcusr] | kMcusrWdrf);
  }
  step_world();
  run_cpu_until(us_to_cycles(now_us_ + opt_.step_us));
  now_us_ += opt_.step_us;
  if (!stack_painted_ && boots_ > 0) stack_painted_ = avr_->data[end_addr_] == kPaint;
  exchange_uart();
  if (!cpu_error_.empty()) finish(sim::StopReason::CpuStopped);
  return !over_;
}

void AvrMission::finish(sim::StopReason why) {
  if (over_) return;
  over_ = true;
  reason_ = why;
}

}  // namespace hm::avrsim

// Rationale
// - Timing: the CPU is the clock (cycle / f_cpu). Pin events are applied between instructions at
//   the first instruction boundary at or after their cycle (<= 4 cycles = 0.25 us late), which is
//   how an asynchronous input reaches the AVR's synchronisers anyway.
// - The physics step is computed ahead of the CPU over the interval the CPU is about to run, with
//   the duty read at its start, so encoder edges land at their interpolated cycles; a sonar fired
//   inside the interval sees the body pose at the end of the step (<= 1 ms ahead: 0.4 mm at the
//   thesis robot's top speed).
// - HC-SR04: the module ignores a trigger while its echo line is busy, and needs >= 10 us high;
//   the echo rises kEchoRiseDelayUs after the trigger's fall (its 8-cycle burst), as in host_sim.
// - Stack: the firmware paints _end..__stack with 0xC5 in .init1; the deepest stack is the
//   distance from __stack to the lowest byte that no longer holds the pattern (a pushed 0xC5 at
//   the very edge would read one byte short, as the firmware's own stack_free_bytes() does).
