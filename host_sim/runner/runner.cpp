// Lockstep runner (see runner.hpp).
#include "hm/sim/runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "hm/app/app.hpp"
#include "hm/app/app_config.hpp"
#include "hm/hal/motor.hpp"
#include "hm/hal/system.hpp"
#include "hm/proto/messages.hpp"
#include "hm/sim/sim_board.hpp"
#include "hm/sim/sim_error.hpp"

namespace hm::sim {
namespace {

SimBoard& board() {
  return SimBoard::instance();
}

// Landmark table <-> "axis:coord:from:to;..." (sensor log meta, so a replay sets the same table).
std::string landmarks_to_text(const std::vector<Landmark>& v) {
  std::ostringstream s;
  for (size_t i = 0; i < v.size(); ++i) {
    s << (i ? ";" : "") << (v[i].axis == LandmarkAxis::X ? "X" : "Y") << ":" << v[i].coord_mm << ":"
      << v[i].from_mm << ":" << v[i].to_mm;
  }
  return s.str();
}

std::vector<Landmark> landmarks_from_text(const std::string& t) {
  std::vector<Landmark> out;
  std::stringstream ss(t);
  std::string item;
  while (std::getline(ss, item, ';')) {
    Landmark l{};
    char axis = 'X';
    long c = 0, f = 0, to = 0;
    if (std::sscanf(item.c_str(), "%c:%ld:%ld:%ld", &axis, &c, &f, &to) != 4) continue;
    l.axis = axis == 'Y' ? LandmarkAxis::Y : LandmarkAxis::X;
    l.coord_mm = static_cast<int32_t>(c);
    l.from_mm = static_cast<int32_t>(f);
    l.to_mm = static_cast<int32_t>(to);
    out.push_back(l);
  }
  return out;
}

/// The landmark table recorded in @p log's header, given to the firmware (none when absent).
void apply_recorded_landmarks(const SensorLog& log) {
  const auto it = log.meta.find("landmarks");
  if (it == log.meta.end()) return;
  const std::vector<Landmark> l = landmarks_from_text(it->second);
  app::app_set_landmarks(l.data(), static_cast<uint8_t>(l.size()));
}

const World& checked_world(const World& world, const RobotConfig& robot) {
  if (!world.start())
    throw SimError(world.source_path(), "the world has no start pose (key 'start')");
  const std::string incompatible = firmware_compatibility(robot);
  if (!incompatible.empty()) throw SimError(robot.name, incompatible);
  return world;
}

RunnerOptions replay_options(RunnerOptions opt, const SensorLog& log) {
  const auto it = log.meta.find("step_us");
  if (it != log.meta.end()) opt.step_us = static_cast<uint32_t>(std::stoul(it->second));
  return opt;
}

}  // namespace

Runner::Runner(const World& world, const RobotConfig& robot, const RunnerOptions& opt)
    : opt_(opt),
      world_(&checked_world(world, robot)),
      plant_(std::make_unique<Plant>(world, robot, *world.start(), opt.seed)),
      frame_{*world.start()},
      wire_(opt.step_us) {
  log_.meta["step_us"] = std::to_string(opt_.step_us);
  log_.meta["seed"] = std::to_string(opt_.seed);
  log_.meta["robot"] = robot.name;
  log_.meta["world"] = world.source_path();
  const Pose2& s = frame_.origin_world;
  char start[96];
  std::snprintf(start, sizeof(start), "%.17g,%.17g,%.17g", s.x_m, s.y_m, s.theta_rad);
  log_.meta["start"] = start;
  boot();
}

Runner::Runner(const SensorLog& log, const World* world, const RunnerOptions& opt)
    : opt_(replay_options(opt, log)), world_(world), replay_(true), log_(log), wire_(opt_.step_us) {
  const auto it = log_.meta.find("start");
  if (it != log_.meta.end()) {
    Pose2& s = frame_.origin_world;
    std::sscanf(it->second.c_str(), "%lf,%lf,%lf", &s.x_m, &s.y_m, &s.theta_rad);
  }
  for (size_t i = 0; i < log_.records.size(); ++i) {
    if (log_.records[i].kind == RecordKind::Sonar) replay_sonar_index_.push_back(i);
  }
  replay_end_us_ = log_.records.empty() ? 0 : log_.records.back().t_us;
  boot();
  apply_recorded_landmarks(log_);
}

Runner::~Runner() {
  board().on_trigger_fall = nullptr;
  board().set_trigger_log_limit(0);
}

void Runner::boot() {
  if (opt_.step_us < 100 || opt_.step_us > 1000) throw SimError("step_us", "must be 100..1000 us");
  SimBoard& b = board();
  b.reset();
  b.set_trigger_log_limit(256);  // the runner answers triggers as they fall; no need for a log
  b.on_trigger_fall = [this](uint8_t sensor, uint32_t fall_us) {
    on_trigger_fall(sensor, fall_us);
  };
  hal::board_init();
  app::BootInfo boot{proto::kResetPowerOn, 0};
  app::app_init(b.time_us(), boot);
  encoder_reads_ = b.encoder_reads;
}

void Runner::reset_firmware(bool watchdog) {
  if (replay_) throw SimError("reset_firmware", "a replayed run cannot reset the firmware");
  SimBoard& b = board();
  const hal::EncoderCounts enc = b.encoders;  // hardware counter registers survive the reset
  b.reset();
  b.on_trigger_fall = [this](uint8_t sensor, uint32_t fall_us) {
    on_trigger_fall(sensor, fall_us);
  };
  b.encoders = enc;
  hal::board_init();
  app::BootInfo info{static_cast<uint8_t>(watchdog ? proto::kResetWatchdog : proto::kResetPowerOn),
                     0};
  app::app_init(b.time_us(), info);
  encoder_reads_ = b.encoder_reads;
  apply_recorded_landmarks(log_);  // the table is part of the firmware image's setup
  ++firmware_resets_;
}

int Runner::set_landmarks_from_world() {
  if (world_ == nullptr || replay_) return 0;
  std::vector<Landmark> table;
  for (const TapeLine& t : world_->tapes()) {
    const Pose2 a = world_to_map(Pose2{t.x0_m, t.y0_m, 0.0});
    const Pose2 b = world_to_map(Pose2{t.x1_m, t.y1_m, 0.0});
    Landmark l{};
    auto mm = [](double m) { return static_cast<int32_t>(std::lround(m * 1000.0)); };
    if (std::fabs(a.x_m - b.x_m) < 0.005) {
      l = Landmark{LandmarkAxis::X, mm(0.5 * (a.x_m + b.x_m)), mm(std::min(a.y_m, b.y_m)),
                   mm(std::max(a.y_m, b.y_m))};
    } else if (std::fabs(a.y_m - b.y_m) < 0.005) {
      l = Landmark{LandmarkAxis::Y, mm(0.5 * (a.y_m + b.y_m)), mm(std::min(a.x_m, b.x_m)),
                   mm(std::max(a.x_m, b.x_m))};
    } else {
      continue;  // the firmware corrects one coordinate: only axis-parallel lines qualify
    }
    if (table.size() < app::kMaxLandmarks) table.push_back(l);
  }
  app::app_set_landmarks(table.data(), static_cast<uint8_t>(table.size()));
  log_.meta["landmarks"] = landmarks_to_text(table);
  return static_cast<int>(table.size());
}

Pose2 Runner::firmware_pose() const {
  const app::AppStatus& st = app::app_status();
  return geo::pose_of_mm_bam(st.x_mm, st.y_mm, st.heading_bam);
}

bool Runner::firmware_window(int16_t& origin_x_cells, int16_t& origin_y_cells, uint8_t& w_cells,
                             uint8_t& h_cells) const {
  return app::app_window(&origin_x_cells, &origin_y_cells, &w_cells, &h_cells);
}

uint8_t Runner::firmware_window_code(int16_t x_cells, int16_t y_cells) const {
  return app::app_window_code(x_cells, y_cells);
}

void Runner::set_run_meta(const std::string& key, const std::string& value) {
  if (!replay_) log_.meta[key] = value;
}

void Runner::on_trigger_fall(uint8_t sensor, uint32_t fall_us) {
  SensorRecord r;
  r.t_us = now_us_;
  r.kind = RecordKind::Sonar;
  r.id = sensor;
  if (replay_) {
    if (replay_sonar_pos_ >= replay_sonar_index_.size()) {
      if (replay_error_.empty())
        replay_error_ = "firmware fired sonar " + std::to_string(sensor) +
                        " at t=" + std::to_string(now_us_) + " us after the log's last echo";
      return;
    }
    const SensorRecord& rec = log_.records[replay_sonar_index_[replay_sonar_pos_++]];
    if ((rec.t_us != now_us_ || rec.id != sensor) && replay_error_.empty()) {
      replay_error_ = "firmware fired sonar " + std::to_string(sensor) +
                      " at t=" + std::to_string(now_us_) + " us, the log has sonar " +
                      std::to_string(rec.id) + " at t=" + std::to_string(rec.t_us) + " us";
    }
    r = rec;
  } else {
    if (sensor >= plant_->robot().sonars.size())
      return;  // no such sensor: the trigger goes unanswered
    const SonarReading s = plant_->fire_sonar(sensor, now_us_);
    r.rise_delay_us = kEchoRiseDelayUs;
    r.width_us = s.echo_us;
    r.echo = s.echo;
    r.range_mm = s.echo ? static_cast<uint32_t>(std::lround(s.range_m * 1000.0)) : 0;
    r.true_range_mm = s.echo ? static_cast<uint32_t>(std::lround(s.true_range_m * 1000.0)) : 0;
    if (opt_.record) log_.records.push_back(r);
  }
  board().inject_echo(sensor, fall_us + r.rise_delay_us, r.width_us);
  if (r.echo) {
    ++echoes_;
  } else {
    ++timeouts_;
  }
}

void Runner::apply_world_inputs(uint32_t dt_us) {
  SimBoard& b = board();
  SimRobot& rb = plant_->robot();
  plant_->drive(DriveCommand{static_cast<double>(b.motor_left_duty) / hal::kMotorDutyMax,
                             static_cast<double>(b.motor_right_duty) / hal::kMotorDutyMax,
                             b.servo_angle_bam * geo::kRadPerBam},
                dt_us);
  rb.body.take_edges();  // the counters below carry the same information; the edge list would grow
                         // forever
  // Counters as the port's 16-bit registers hold them (two's complement for quadrature).
  b.encoders.left =
      static_cast<uint16_t>(static_cast<uint64_t>(rb.body.encoder_count(0)) & 0xFFFFu);
  b.encoders.right =
      static_cast<uint16_t>(static_cast<uint64_t>(rb.body.encoder_count(1)) & 0xFFFFu);
  b.encoders.invalid = 0;
  FloorAdc adc;
  if (plant_->sample_floor(now_us_, adc)) {
    SensorRecord r;
    r.t_us = now_us_;
    r.kind = RecordKind::Adc;
    for (uint8_t i = 0; i < 3; ++i) b.adc[i] = r.adc[i] = adc.counts[i];
    if (opt_.record) log_.records.push_back(r);
  }
}

void Runner::apply_replay_inputs() {
  SimBoard& b = board();
  while (replay_pos_ < log_.records.size() && log_.records[replay_pos_].t_us <= now_us_) {
    const SensorRecord& r = log_.records[replay_pos_++];
    switch (r.kind) {
      case RecordKind::Encoder:
        b.encoders = hal::EncoderCounts{r.enc[0], r.enc[1], r.enc[2]};
        break;
      case RecordKind::Adc:
        for (uint8_t i = 0; i < 3; ++i) b.adc[i] = r.adc[i];
        break;
      case RecordKind::Imu:
        if (imu_sink_) imu_sink_(r.imu);
        break;
      case RecordKind::Sonar:
      case RecordKind::End:
        break;
    }
  }
}

void Runner::sample_imu() {
  SensorRecord r;
  if (!plant_->sample_imu(now_us_, r.imu)) return;
  r.t_us = now_us_;
  r.kind = RecordKind::Imu;
  r.id = r.imu.has_mag ? 1 : 0;
  if (opt_.record) log_.records.push_back(r);
  if (imu_sink_) imu_sink_(r.imu);
}

void Runner::record_encoders() {
  SimBoard& b = board();
  if (b.encoder_reads == encoder_reads_) return;
  encoder_reads_ = b.encoder_reads;
  if (replay_ || !opt_.record) return;
  SensorRecord r;
  r.t_us = now_us_;
  r.kind = RecordKind::Encoder;
  r.enc[0] = b.encoders.left;
  r.enc[1] = b.encoders.right;
  r.enc[2] = b.encoders.invalid;
  log_.records.push_back(r);
}

void Runner::move_uart(double now_s) {
  SimBoard& b = board();
  wire_.earn_step();
  const size_t n_up = wire_.take_up(b.uart_tx.size());
  if (n_up > 0) {
    std::vector<uint8_t> chunk(b.uart_tx.begin(),
                               b.uart_tx.begin() + static_cast<std::ptrdiff_t>(n_up));
    b.uart_tx.erase(b.uart_tx.begin(), b.uart_tx.begin() + static_cast<std::ptrdiff_t>(n_up));
    if (peer_ != nullptr) peer_->from_firmware(chunk.data(), chunk.size(), now_s);
  }
  if (peer_ != nullptr) peer_->to_firmware(now_s, wire_.down_queue());
  const size_t n_down = wire_.take_down(SIZE_MAX);
  if (n_down > 0) {
    b.push_rx(wire_.down_front(), n_down);
    wire_.pop_down(n_down);
  }
}

bool Runner::step() {
  if (over_) return false;
  SimBoard& b = board();
  now_us_ += opt_.step_us;
  b.advance_us(opt_.step_us);
  if (replay_) {
    apply_replay_inputs();
  } else {
    apply_world_inputs(opt_.step_us);
    sample_imu();
  }
  app::app_step(b.time_us());
  record_encoders();
  move_uart(now_s());
  if (b.watchdog_expired()) {
    end(StopReason::Watchdog);
  } else if (replay_ && !replay_error_.empty()) {
    end(StopReason::ReplayDiverged);
  } else if (replay_ && now_us_ >= replay_end_us_) {
    end(StopReason::ReplayEnd);
  } else if (!replay_ && now_s() >= opt_.max_sim_s - 1e-9) {
    end(StopReason::MaxTime);
  }
  return !over_;
}

void Runner::finish(StopReason why) {
  if (!over_) end(why);
}

void Runner::end(StopReason why) {
  over_ = true;
  reason_ = why;
  if (!replay_ && opt_.record) {
    SensorRecord r;
    r.t_us = now_us_;
    r.kind = RecordKind::End;
    log_.records.push_back(r);
  }
}

StopReason Runner::run() {
  while (step()) {
  }
  return reason_;
}

void Runner::add_report(nlohmann::ordered_json& rep, double) const {
  const app::AppStatus& st = app::app_status();
  rep["runner"] = {{"step_us", opt_.step_us},
                   {"echoes", echoes_},
                   {"timeouts", timeouts_},
                   {"bytes_to_bridge", bytes_to_peer()},
                   {"bytes_to_firmware", bytes_to_firmware()}};
  rep["firmware_counters"] = {{"rx_frames", st.rx_frames},
                              {"rx_rejected", st.rx_rejected},
                              {"tx_frames", st.tx_frames},
                              {"tx_dropped", st.tx_dropped},
                              {"sonar_readings", st.sonar_readings},
                              {"sonar_rejected", st.sonar_rejected},
                              {"strips_sent", st.strips_sent},
                              {"strips_dropped", st.strips_dropped},
                              {"scrolls_deferred", st.scrolls_deferred},
                              {"window_restarts", st.window_restarts},
                              {"deltas_sent", st.deltas_sent},
                              {"landmark_fixes", st.landmark_fixes},
                              {"landmark_rejects", st.landmark_rejects},
                              {"loop_overruns", st.loop_overruns}};
}

}  // namespace hm::sim

// Rationale
// - Step order: the duties the firmware set in the previous step drive the physics over this
//   step, the encoders then show where the wheels are now, and app_step() sees them; a trigger
//   that falls inside app_step() is answered at once by firing the world's sonar at the current
//   pose and queueing the echo edges in the future (SimBoard releases them when time gets there).
// - The sensor log keeps only what the firmware can observe: the encoder counters at the steps
//   where it read them (hal::encoder_read counts calls), not every physics step. Replaying those
//   values at those steps gives the firmware bit-identical inputs; any difference in its own
//   behaviour (a trigger at another time) is reported as a divergence instead of silently mapping
//   garbage.
// - The UART is paced by the plant's UartWire (115200 8N1, byte credit per step).
