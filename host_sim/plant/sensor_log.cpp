// sensors.csv writer and reader (see sensor_log.hpp).
#include "hm/sim/sensor_log.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "hm/sim/sim_error.hpp"

namespace hm::sim {
namespace {

const char* kind_name(RecordKind k) {
  switch (k) {
    case RecordKind::Sonar:
      return "sonar";
    case RecordKind::Encoder:
      return "enc";
    case RecordKind::Adc:
      return "adc";
    case RecordKind::Imu:
      return "imu";
    case RecordKind::End:
      return "end";
  }
  return "end";
}

constexpr const char* kHeader =
    "# handymap-sim sensor stream v1 (the raw inputs of the firmware and the bridge)\n"
    "# columns: t_us = simulated time (us since boot), kind, id, v1..v5; by kind:\n"
    "#   sonar: t_us = trigger fall, id = sensor, v1 = echo rise delay us, v2 = echo width us "
    "(timeout width when no echo), v3 = echo 1/0, v4 = measured range mm, v5 = true range mm\n"
    "#   enc:   counters as the firmware read them: v1 = left, v2 = right (uint16, wrapping), "
    "v3 = invalid transitions\n"
    "#   adc:   v1 = light left, v2 = light right, v3 = ground (10 bit)\n"
    "#   imu:   id = 1 when the magnetometer is included; v1 = gyro z rad/s, v2 = accel x m/s^2, "
    "v3 = accel y m/s^2, v4 = mag x uT, v5 = mag y uT (base_link)\n"
    "#   end:   the last step of the run\n";

}  // namespace

std::string write_sensor_log(const SensorLog& log, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path + ": cannot open for writing";
  std::fputs(kHeader, f);
  for (const auto& [k, v] : log.meta) std::fprintf(f, "# meta %s=%s\n", k.c_str(), v.c_str());
  std::fputs("t_us,kind,id,v1,v2,v3,v4,v5\n", f);
  for (const SensorRecord& r : log.records) {
    const unsigned long long t = static_cast<unsigned long long>(r.t_us);
    switch (r.kind) {
      case RecordKind::Sonar:
        std::fprintf(f, "%llu,sonar,%u,%u,%u,%d,%u,%u\n", t, r.id, r.rise_delay_us, r.width_us,
                     r.echo ? 1 : 0, r.range_mm, r.true_range_mm);
        break;
      case RecordKind::Encoder:
        std::fprintf(f, "%llu,enc,0,%u,%u,%u,,\n", t, r.enc[0], r.enc[1], r.enc[2]);
        break;
      case RecordKind::Adc:
        std::fprintf(f, "%llu,adc,0,%u,%u,%u,,\n", t, r.adc[0], r.adc[1], r.adc[2]);
        break;
      case RecordKind::Imu:
        std::fprintf(f, "%llu,imu,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, r.imu.has_mag ? 1 : 0,
                     r.imu.gyro_z_rad_s, r.imu.accel_x_m_s2, r.imu.accel_y_m_s2, r.imu.mag_x_ut,
                     r.imu.mag_y_ut);
        break;
      case RecordKind::End:
        std::fprintf(f, "%llu,%s,0,,,,,\n", t, kind_name(r.kind));
        break;
    }
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  return ok ? "" : path + ": write failed";
}

SensorLog read_sensor_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SimError(path, "cannot open");
  SensorLog log;
  std::string line;
  size_t line_no = 0;
  bool saw_columns = false;
  auto bad = [&](const std::string& what) {
    throw SimError(path, "line " + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::string tag = "# meta ";
      if (line.compare(0, tag.size(), tag) == 0) {
        const size_t eq = line.find('=', tag.size());
        if (eq == std::string::npos) bad("meta line without '='");
        log.meta[line.substr(tag.size(), eq - tag.size())] = line.substr(eq + 1);
      }
      continue;
    }
    if (!saw_columns) {
      if (line.rfind("t_us,kind", 0) != 0)
        bad("expected the column line 't_us,kind,id,v1,v2,v3,v4,v5'");
      saw_columns = true;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    while (f.size() < 8) f.emplace_back();
    char* end = nullptr;
    auto u64 = [&](const std::string& s) -> uint64_t {
      if (s.empty()) bad("missing number");
      const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
      if (*end != '\0') bad("bad number '" + s + "'");
      return v;
    };
    auto dbl = [&](const std::string& s) -> double {
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0') bad("bad number '" + s + "'");
      return v;
    };
    SensorRecord r;
    r.t_us = u64(f[0]);
    if (!log.records.empty() && r.t_us < log.records.back().t_us) bad("time goes backwards");
    const std::string& k = f[1];
    if (k == "sonar") {
      r.kind = RecordKind::Sonar;
      r.id = static_cast<uint8_t>(u64(f[2]));
      r.rise_delay_us = static_cast<uint32_t>(u64(f[3]));
      r.width_us = static_cast<uint32_t>(u64(f[4]));
      r.echo = u64(f[5]) != 0;
      r.range_mm = static_cast<uint32_t>(u64(f[6]));
      r.true_range_mm = static_cast<uint32_t>(u64(f[7]));
    } else if (k == "enc" || k == "adc") {
      r.kind = k == "enc" ? RecordKind::Encoder : RecordKind::Adc;
      uint16_t* v = k == "enc" ? r.enc : r.adc;
      for (int i = 0; i < 3; ++i) v[i] = static_cast<uint16_t>(u64(f[static_cast<size_t>(3 + i)]));
    } else if (k == "imu") {
      r.kind = RecordKind::Imu;
      r.id = static_cast<uint8_t>(u64(f[2]));
      r.imu.t_us = r.t_us;
      r.imu.has_mag = r.id != 0;
      r.imu.gyro_z_rad_s = dbl(f[3]);
      r.imu.accel_x_m_s2 = dbl(f[4]);
      r.imu.accel_y_m_s2 = dbl(f[5]);
      r.imu.mag_x_ut = dbl(f[6]);
      r.imu.mag_y_ut = dbl(f[7]);
    } else if (k == "end") {
      r.kind = RecordKind::End;
    } else {
      bad("unknown kind '" + k + "' (sonar, enc, adc, imu, end)");
    }
    log.records.push_back(r);
  }
  if (!saw_columns) throw SimError(path, "not a handymap-sim sensors.csv (no column line)");
  if (log.records.empty() || log.records.back().kind != RecordKind::End) {
    throw SimError(path, "truncated: no final 'end' record");
  }
  return log;
}

}  // namespace hm::sim
