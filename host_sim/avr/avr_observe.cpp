// What the harness observes of the firmware image (see avr_mission.hpp): the frames it sends,
// decoded independently of the peer (FirmwareTraffic), and the AVR section of the run's report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "hm/avrsim/avr_mission.hpp"
#include "hm/proto/codec.hpp"
#include "hm/status.hpp"

namespace hm::avrsim {
namespace {

double mhz(uint64_t cycles, double wall_s) {
  return wall_s > 0.0 ? static_cast<double>(cycles) / wall_s / 1e6 : 0.0;
}

nlohmann::ordered_json traffic_json(const AvrMission& m) {
  const FirmwareTraffic& t = m.traffic();
  using proto::MsgType;
  auto n = [&](MsgType ty) { return t.by_type[static_cast<uint8_t>(ty)]; };
  nlohmann::ordered_json hello = {
      {"received", t.hellos},
      {"valid", t.hello_valid},
      {"protocol_version", t.hello.protocol_version},
      {"schema_hash", t.hello.schema_hash},
      {"mcu_id", t.hello.mcu_id},
      {"board_name",
       std::string(t.hello.board_name, strnlen(t.hello.board_name, sizeof(t.hello.board_name)))},
      {"grid_w_cells", t.hello.grid_w_cells},
      {"grid_h_cells", t.hello.grid_h_cells},
      {"cell_mm", t.hello.cell_mm},
      {"sonar_count", t.hello.sonar_count},
      {"reset_cause_flags", t.hello.reset_cause_flags},
      {"last_assert_id", t.hello.last_assert_id}};
  nlohmann::ordered_json frames = {{"total", t.frames},
                                   {"rejected", t.rejected_frames},
                                   {"decode_errors", t.decode_errors},
                                   {"hello", n(MsgType::Hello)},
                                   {"telemetry", n(MsgType::Telemetry)},
                                   {"sonar_scan", n(MsgType::SonarScan)},
                                   {"grid_delta", n(MsgType::GridDelta)},
                                   {"grid_strip", n(MsgType::GridStrip)},
                                   {"status_log", n(MsgType::StatusLog)},
                                   {"ack", n(MsgType::Ack)},
                                   {"pong", n(MsgType::Pong)}};
  const PinCounters& p = m.pins();
  nlohmann::ordered_json sonar = {{"triggers", p.triggers},
                                  {"short_triggers", p.short_triggers},
                                  {"busy_triggers", p.busy_triggers},
                                  {"echoes_injected", p.echoes},
                                  {"timeouts_injected", p.timeouts},
                                  {"readings_reported", t.sonar_readings},
                                  {"readings_ok", t.sonar_ok},
                                  {"readings_in_range", t.sonar_in_range},
                                  {"readings_matching_injected", t.sonar_matched},
                                  {"min_range_mm", t.sonar_ok ? t.sonar_min_mm : 0},
                                  {"max_range_mm", t.sonar_max_mm}};
  nlohmann::ordered_json enc = {{"edges_driven", p.encoder_edges},
                                {"true_left_counts", m.robot()->body.encoder_position(0)},
                                {"true_right_counts", m.robot()->body.encoder_position(1)},
                                {"true_left_transitions", m.robot()->body.encoder_count(0)},
                                {"true_right_transitions", m.robot()->body.encoder_count(1)},
                                {"firmware_left_counts", t.last_telemetry.enc_left_counts},
                                {"firmware_right_counts", t.last_telemetry.enc_right_counts}};
  nlohmann::ordered_json fw = {
      {"boots", m.boots()},
      {"watchdog_resets", m.watchdog_resets()},
      {"cpu_error", m.cpu_error()},
      {"status_logs", t.status_logs},
      {"reported_min_free_stack_bytes", t.status_logs ? t.min_free_stack_bytes : 0},
      {"loop_overruns", t.loop_overruns},
      {"worst_tick_us", t.worst_tick_us},
      {"assert_events", t.assert_events}};
  nlohmann::ordered_json stack = {
      {"ram_bytes", m.ram_bytes()},
      {"static_ram_bytes", m.static_ram_bytes()},
      {"painted_bytes", m.painted_bytes()},
      {"painted", m.stack_painted()},
      {"high_water_bytes", m.stack_high_water_bytes()},
      {"never_used_bytes", m.painted_bytes() - m.stack_high_water_bytes()}};
  const IsrLatency& il = m.isr_latency();
  const double cyc_per_us = 16.0;
  sonar["echo_isr_entries"] = il.echo_isr_entries;
  sonar["echo_isr_latency_mean_us"] =
      il.echo_isr_entries ? static_cast<double>(il.echo_latency_sum_cycles) /
                                static_cast<double>(il.echo_isr_entries) / cyc_per_us
                          : 0.0;
  sonar["echo_isr_latency_max_us"] = static_cast<double>(il.echo_latency_max_cycles) / cyc_per_us;
  sonar["echo_isr_latency_over_100us"] = il.echo_latency_over_100us;
  return {{"hello", hello},
          {"frames", frames},
          {"sonar", sonar},
          {"encoders", enc},
          {"firmware", fw},
          {"stack", stack},
          {"uart", {{"bytes_up", p.uart_bytes_up}, {"bytes_down", p.uart_bytes_down}}}};
}

}  // namespace

void AvrMission::tap(const uint8_t* data, size_t n) {
  traffic_.bytes += n;
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f{};
    const Status s = decoder_.push(data[i], &f);
    if (s == Status::Empty) continue;
    if (s != Status::Ok) {
      ++traffic_.rejected_frames;
      continue;
    }
    ++traffic_.frames;
    ++traffic_.by_type[static_cast<uint8_t>(f.type) & 63u];
    switch (f.type) {
      case proto::MsgType::Hello: {
        proto::Hello h{};
        if (proto::decode_message(f, &h) != Status::Ok) {
          ++traffic_.decode_errors;
          break;
        }
        ++traffic_.hellos;
        traffic_.hello = h;
        traffic_.hello_valid =
            proto::check_peer(h.protocol_version, h.schema_hash) == proto::PeerCheck::Ok;
        break;
      }
      case proto::MsgType::Telemetry: {
        proto::Telemetry t{};
        if (proto::decode_message(f, &t) != Status::Ok) {
          ++traffic_.decode_errors;
          break;
        }
        ++traffic_.telemetry;
        traffic_.has_telemetry = true;
        traffic_.last_telemetry = t;
        break;
      }
      case proto::MsgType::SonarScan: {
        proto::SonarScan sc{};
        if (proto::decode_message(f, &sc) != Status::Ok) {
          ++traffic_.decode_errors;
          break;
        }
        for (uint8_t k = 0; k < sc.count && k < proto::SonarScan::kMaxReadings; ++k) {
          const proto::SonarReading& r = sc.readings[k];
          ++traffic_.sonar_readings;
          if (r.status != static_cast<uint8_t>(Status::Ok)) continue;
          ++traffic_.sonar_ok;
          traffic_.sonar_min_mm = std::min(traffic_.sonar_min_mm, r.range_mm);
          traffic_.sonar_max_mm = std::max(traffic_.sonar_max_mm, r.range_mm);
          if (r.range_mm >= 20 && r.range_mm <= 4000) ++traffic_.sonar_in_range;
          // A swept sonar's readings are indexed by servo step: they all come from sonar 0.
          const size_t pin = sonars_.size() == 1 ? 0 : r.sensor_index;
          if (pin < sonars_.size()) {
            bool matched = false;
            for (const Injected& inj : sonars_[pin].recent) {
              const double tol = 0.03 * inj.range_mm + 15.0;
              matched = matched || std::fabs(static_cast<double>(r.range_mm) - inj.range_mm) <= tol;
            }
            if (matched) ++traffic_.sonar_matched;
          }
        }
        break;
      }
      case proto::MsgType::StatusLog: {
        proto::StatusLog l{};
        if (proto::decode_message(f, &l) != Status::Ok) {
          ++traffic_.decode_errors;
          break;
        }
        ++traffic_.status_logs;
        traffic_.min_free_stack_bytes = std::min(traffic_.min_free_stack_bytes, l.free_stack_bytes);
        traffic_.loop_overruns = l.loop_overruns;
        traffic_.worst_tick_us = std::max(traffic_.worst_tick_us, l.worst_tick_us);
        if (l.event_id == static_cast<uint16_t>(proto::EventId::AssertFailed))
          ++traffic_.assert_events;
        break;
      }
      default:
        break;
    }
  }
}

void AvrMission::add_report(nlohmann::ordered_json& rep, double wall_s) const {
  rep["elf"] = opt_.elf_path;
  rep["mcu"] = opt_.mcu;
  rep["f_cpu_hz"] = opt_.f_cpu_hz;
  rep["avr_cycles"] = cycles();
  rep["emulated_mhz"] = mhz(cycles(), wall_s);
  rep["avr"] = traffic_json(*this);
}

std::string AvrMission::progress_note(double wall_s) const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), ", %.1f MHz emulated, %llu frames", mhz(cycles(), wall_s),
                static_cast<unsigned long long>(traffic_.frames));
  return buf;
}

std::string AvrMission::summary_note(double wall_s) const {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "; %.1f MHz emulated, stack high-water %u B of %u B painted",
                mhz(cycles(), wall_s), stack_high_water_bytes(), painted_bytes());
  return buf;
}

}  // namespace hm::avrsim
