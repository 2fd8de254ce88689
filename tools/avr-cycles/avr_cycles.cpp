// avr-cycles: runs an AVR benchmark ELF in simavr and reports exact cycle counts between the
// markers the firmware writes (protocol in mcu/bench/bench_main.cpp):
//   GPIOR2 label characters ('\0' ends), GPIOR0 1 = begin, 2 = end, 3 = 32-bit value follows on
//   GPIOR1 (LSB first), 0xFF = finished.
// Segments with the same label are summed; a value right after an end is that segment's unit
// count. Prints a table and checks optional limits:
//   --max-per-unit LABEL=N   total cycles / total units of LABEL must be <= N
//   --max-per-seg LABEL=N    the slowest segment of LABEL must take <= N cycles
//   --expect LABEL=HEX       the value reported under LABEL must equal HEX
// Exit status: 0 all checks pass, 1 a check failed or a label is missing, 2 cannot run the ELF.
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

#include <CLI/CLI.hpp>

#include <cinttypes>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

// Data addresses of GPIOR0/1/2 on the ATmega2560/328P (I/O 0x1E, 0x2A, 0x2B).
constexpr avr_io_addr_t kGpior0 = 0x3E;
constexpr avr_io_addr_t kGpior1 = 0x4A;
constexpr avr_io_addr_t kGpior2 = 0x4B;

struct Segment {
  uint64_t count = 0;
  uint64_t cycles = 0;
  uint64_t units = 0;
  uint64_t max_cycles = 0;
  uint64_t min_cycles = UINT64_MAX;
};

struct Recorder {
  std::string pending_label;
  std::string label;
  std::vector<std::string> order;
  std::map<std::string, Segment> segments;
  std::map<std::string, uint32_t> values;
  uint64_t begin_cycle = 0;
  bool in_segment = false;
  bool just_ended = false;
  int value_bytes = -1;
  uint32_t value = 0;
  bool finished = false;
  std::string error;

  void on_marker(uint8_t v, uint64_t cycle) {
    if (v == 1) {
      if (in_segment) error = "nested begin in " + label;
      in_segment = true;
      just_ended = false;
      begin_cycle = cycle;
    } else if (v == 2) {
      if (!in_segment) error = "end without begin";
      in_segment = false;
      const uint64_t d = cycle - begin_cycle;
      if (!segments.count(label)) order.push_back(label);
      Segment& s = segments[label];
      ++s.count;
      s.cycles += d;
      if (d > s.max_cycles) s.max_cycles = d;
      if (d < s.min_cycles) s.min_cycles = d;
      just_ended = true;
    } else if (v == 3) {
      value_bytes = 0;
      value = 0;
    } else if (v == 0xFF) {
      finished = true;
    }
  }
  void on_value_byte(uint8_t b) {
    if (value_bytes < 0) return;
    value |= static_cast<uint32_t>(b) << (8 * value_bytes);
    if (++value_bytes < 4) return;
    value_bytes = -1;
    if (just_ended) {
      segments[label].units += value;
      just_ended = false;
    } else {
      if (!values.count(label)) order.push_back(label);
      values[label] = value;
    }
  }
  void on_label_char(uint8_t c) {
    if (c == 0) {
      label = pending_label;
      pending_label.clear();
      just_ended = false;
    } else {
      pending_label.push_back(static_cast<char>(c));
    }
  }
};

void write_gpior(avr_t* avr, avr_io_addr_t addr, uint8_t v, void* param) {
  auto* rec = static_cast<Recorder*>(param);
  avr->data[addr] = v;
  if (addr == kGpior0) rec->on_marker(v, avr->cycle);
  if (addr == kGpior1) rec->on_value_byte(v);
  if (addr == kGpior2) rec->on_label_char(v);
}

bool split_check(const std::string& s, std::string& label, std::string& num) {
  const auto eq = s.rfind('=');
  if (eq == std::string::npos) return false;
  label = s.substr(0, eq);
  num = s.substr(eq + 1);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cycle-exact AVR benchmark runner (simavr)"};
  std::string elf_path;
  std::string mcu = "atmega2560";
  uint32_t freq = 16000000;
  uint64_t max_cycles = 2000000000ULL;
  std::vector<std::string> per_unit, per_seg, expects;
  std::string profile_label;
  std::string profile_out;
  app.add_option("elf", elf_path, "benchmark ELF")->required();
  app.add_option("--mcu", mcu, "simavr MCU name");
  app.add_option("--freq", freq, "clock, Hz");
  app.add_option("--max-cycles", max_cycles, "give up after this many cycles");
  app.add_option("--max-per-unit", per_unit, "LABEL=N: cycles per unit limit");
  app.add_option("--max-per-seg", per_seg, "LABEL=N: slowest segment limit, cycles");
  app.add_option("--expect", expects, "LABEL=HEX: expected reported value");
  app.add_option("--profile", profile_label,
                 "LABEL: count cycles per flash address inside its segments");
  app.add_option("--profile-out", profile_out,
                 "file for the profile (byte address, cycles), default stdout");
  CLI11_PARSE(app, argc, argv);

  FILE* probe = std::fopen(elf_path.c_str(), "rb");
  if (probe == nullptr) {
    std::fprintf(stderr, "avr-cycles: cannot open %s (build the AVR preset first)\n",
                 elf_path.c_str());
    return 2;
  }
  std::fclose(probe);
  elf_firmware_t fw{};
  if (elf_read_firmware(elf_path.c_str(), &fw) != 0) {
    std::fprintf(stderr, "avr-cycles: cannot read ELF %s\n", elf_path.c_str());
    return 2;
  }
  avr_t* avr = avr_make_mcu_by_name(mcu.c_str());
  if (avr == nullptr) {
    std::fprintf(stderr, "avr-cycles: unknown MCU %s\n", mcu.c_str());
    return 2;
  }
  avr_init(avr);
  avr->frequency = freq;
  avr->log = 0;
  avr_load_firmware(avr, &fw);
  Recorder rec;
  avr_register_io_write(avr, kGpior0, write_gpior, &rec);
  avr_register_io_write(avr, kGpior1, write_gpior, &rec);
  avr_register_io_write(avr, kGpior2, write_gpior, &rec);
  int state = cpu_Running;
  std::map<uint32_t, uint64_t> profile;
  while (!rec.finished && state != cpu_Done && state != cpu_Crashed && avr->cycle < max_cycles) {
    const uint32_t pc = avr->pc;
    const uint64_t c0 = avr->cycle;
    state = avr_run(avr);
    if (!profile_label.empty() && rec.in_segment && rec.label == profile_label)
      profile[pc] += avr->cycle - c0;
  }
  if (!profile_label.empty()) {
    FILE* out = profile_out.empty() ? stdout : std::fopen(profile_out.c_str(), "w");
    if (out == nullptr) {
      std::fprintf(stderr, "avr-cycles: cannot write %s\n", profile_out.c_str());
      return 2;
    }
    for (const auto& [pc, cycles] : profile) std::fprintf(out, "%x %" PRIu64 "\n", pc, cycles);
    if (out != stdout) std::fclose(out);
  }
  if (!rec.finished) {
    std::fprintf(stderr, "avr-cycles: benchmark did not finish (state %d, %" PRIu64 " cycles)\n",
                 state, static_cast<uint64_t>(avr->cycle));
    return 2;
  }
  if (!rec.error.empty()) {
    std::fprintf(stderr, "avr-cycles: protocol error: %s\n", rec.error.c_str());
    return 2;
  }

  std::printf("%-24s %6s %12s %10s %10s %10s %12s\n", "label", "segs", "cycles", "units",
              "cyc/unit", "max/seg", "mean/seg");
  for (const auto& name : rec.order) {
    if (rec.values.count(name)) {
      std::printf("%-24s value 0x%08" PRIx32 "\n", name.c_str(), rec.values[name]);
      continue;
    }
    const Segment& s = rec.segments[name];
    const double per_unit_v =
        s.units ? static_cast<double>(s.cycles) / static_cast<double>(s.units) : 0.0;
    std::printf("%-24s %6" PRIu64 " %12" PRIu64 " %10" PRIu64 " %10.2f %10" PRIu64 " %12.1f\n",
                name.c_str(), s.count, s.cycles, s.units, per_unit_v, s.max_cycles,
                static_cast<double>(s.cycles) / static_cast<double>(s.count));
  }
  std::printf("total %" PRIu64 " cycles (%.3f s at %u Hz)\n", static_cast<uint64_t>(avr->cycle),
              static_cast<double>(avr->cycle) / freq, freq);

  int fail = 0;
  std::string label, num;
  for (const auto& c : per_unit) {
    if (!split_check(c, label, num) || !rec.segments.count(label) ||
        rec.segments[label].units == 0) {
      std::printf("CHECK FAIL %s: no such segment with units\n", c.c_str());
      fail = 1;
      continue;
    }
    const Segment& s = rec.segments[label];
    const double v = static_cast<double>(s.cycles) / static_cast<double>(s.units);
    const bool ok = v <= std::stod(num);
    std::printf("CHECK %s %s: %.2f cycles/unit (limit %s)\n", ok ? "ok  " : "FAIL", label.c_str(),
                v, num.c_str());
    fail |= ok ? 0 : 1;
  }
  for (const auto& c : per_seg) {
    if (!split_check(c, label, num) || !rec.segments.count(label)) {
      std::printf("CHECK FAIL %s: no such segment\n", c.c_str());
      fail = 1;
      continue;
    }
    const uint64_t v = rec.segments[label].max_cycles;
    const bool ok = v <= std::stoull(num);
    std::printf("CHECK %s %s: slowest %" PRIu64 " cycles (limit %s)\n", ok ? "ok  " : "FAIL",
                label.c_str(), v, num.c_str());
    fail |= ok ? 0 : 1;
  }
  for (const auto& c : expects) {
    if (!split_check(c, label, num) || !rec.values.count(label)) {
      std::printf("CHECK FAIL %s: no such value\n", c.c_str());
      fail = 1;
      continue;
    }
    const uint32_t want = static_cast<uint32_t>(std::stoul(num, nullptr, 16));
    const bool ok = rec.values[label] == want;
    std::printf("CHECK %s %s: 0x%08" PRIx32 " (expected 0x%08" PRIx32 ")\n", ok ? "ok  " : "FAIL",
                label.c_str(), rec.values[label], want);
    fail |= ok ? 0 : 1;
  }
  return fail;
}
