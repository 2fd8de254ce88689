// BridgeCore's odometry + gyro fusion driven by a noise-free robot (issue 13): the inputs are
// perfect but as the real ones are shaped. The firmware clock differs from the bridge's by an
// unknown offset and its frames arrive milliseconds late; encoders are quantised to 2.75 mm a
// count, integrated by the firmware at 100 Hz and reported at 10 Hz rounded to mm and bam16;
// motors lag their command, so the robot coasts after each stop; the gyro reports, every 5 ms in
// the bridge's clock, the mean rate since its previous sample; Pings are answered with the
// firmware's clock; PoseCorrections are applied and acknowledged as the firmware does.
// Perfect inputs must give a fused pose on the truth, and a gyro bias that stays what it is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <vector>

#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/link/bridge_core.hpp"
#include "link_test_util.hpp"

namespace hm::link {
namespace {

using testing::FakeFirmware;
using testing::parse_frames;
using testing::RxFrame;

constexpr double kPi = 3.14159265358979323846;
constexpr double kBase_m = 0.150;
constexpr double kMmPerCount = 2.75;  // 42 mm wheels, 48 counts a turn
constexpr double kMotorTau_s = 0.05;

double wrap(double a) {
  return std::remainder(a, 2.0 * kPi);
}

/// One commanded segment: body speed and yaw rate for a duration; both zero = motors off.
struct Segment {
  double v_m_s, omega_rad_s, duration_s;
};

/// Rest, then straights, arcs both ways, spins, a reverse, each followed by a short stop (the
/// robot coasts to rest), and a few longer rests.
std::vector<Segment> drive() {
  std::vector<Segment> d{{0.0, 0.0, 2.0}};
  for (int lap = 0; lap < 6; ++lap) {
    d.push_back({0.30, 0.0, 3.0});
    d.push_back({0.0, 0.0, 0.3});
    d.push_back({0.0, 2.5, 0.7});  // spin ~100 degrees
    d.push_back({0.0, 0.0, 0.25});
    d.push_back({0.25, 0.8, 2.0});   // arc left
    d.push_back({0.20, -1.1, 1.5});  // arc right, no stop between
    d.push_back({0.0, 0.0, lap % 2 == 0 ? 1.5 : 0.2});
    d.push_back({-0.15, 0.0, 1.0});  // reverse
    d.push_back({0.0, 0.0, 0.3});
    d.push_back({0.01, 0.1, 2.0});  // creep: a count every few Telemetry periods
    d.push_back({0.0, -3.0, 0.5});
    d.push_back({0.0, 0.0, 0.4});
  }
  return d;
}

/// The robot, its firmware and the link, stepped at 1 ms of firmware time.
class Rig {
 public:
  struct Options {
    double clock_offset_s = 1234.5678;  ///< bridge clock - firmware clock
    uint32_t send_delay_ms = 4;  ///< sensing -> Telemetry task -> end of the frame on the wire
    uint32_t link_delay_ms = 2;  ///< one way, Pings, Pongs, corrections and Acks
    double gyro_bias_rad_s = 0.0;
    double pose_correction_hz = 0.0;
  };
  struct Error {
    double max_pos_m = 0.0, max_theta_rad = 0.0, end_pos_m = 0.0, end_odo_m = 0.0;
  };

  explicit Rig(const Options& o) : o_(o), core_(config(o), &imu_) {}

  /// Drives the script; compares every fused pose with the truth at its Telemetry's time.
  Error run(const std::vector<Segment>& script) {
    Error e;
    feed(fw_.frame(FakeFirmware::hello()), 0);
    uint32_t t_ms = 0;
    for (const Segment& seg : script) {
      const uint32_t end_ms = t_ms + static_cast<uint32_t>(std::lround(seg.duration_s * 1000.0));
      for (; t_ms < end_ms; ++t_ms) step(t_ms, seg, e);
    }
    e.end_pos_m = std::hypot(core_.fused_pose().x_m - truth_at_stamp_.x,
                             core_.fused_pose().y_m - truth_at_stamp_.y);
    e.end_odo_m =
        std::hypot(odo_at_stamp_.x - truth_at_stamp_.x, odo_at_stamp_.y - truth_at_stamp_.y);
    std::printf(
        "[ fusion ] %.0f s: fused heading error max %.2e rad, position max %.4f m, end %.4f m "
        "(odometry %.4f m), bias %.2e rad/s, %llu rest intervals, %llu corrections\n",
        t_ms / 1000.0, e.max_theta_rad, e.max_pos_m, e.end_pos_m, e.end_odo_m,
        core_.ekf().gyro_bias_rad_s(),
        static_cast<unsigned long long>(core_.stats().rest_intervals),
        static_cast<unsigned long long>(core_.stats().pose_corrections_applied));
    return e;
  }
  const BridgeCore& core() const { return core_; }

 private:
  struct P {
    double x = 0.0, y = 0.0, th = 0.0;
  };
  struct Msg {
    uint32_t at_ms;
    std::vector<uint8_t> bytes;
  };
  struct Snapshot {
    uint32_t time_ms;
    int32_t x_mm, y_mm;
    uint16_t bam;
  };

  static BridgeConfig config(const Options& o) {
    BridgeConfig c;
    c.explore = "none";
    c.stats_log_period_s = 0.0;
    c.pose_correction_hz = o.pose_correction_hz;
    return c;
  }
  double bridge_s(uint32_t t_ms) const { return t_ms / 1000.0 + o_.clock_offset_s; }
  void feed(const std::vector<uint8_t>& b, uint32_t t_ms) {
    core_.on_bytes(b.data(), b.size(), bridge_s(t_ms));
  }

  void step(uint32_t t_ms, const Segment& seg, Error& e) {
    physics(seg);
    if (t_ms % 5 == 2) gyro_sample(t_ms);
    if (t_ms % 10 == 0) sense();
    if (t_ms % 100 == 0) {
      up_.push_back(Msg{t_ms + o_.send_delay_ms, fw_.frame(telemetry(t_ms, seg))});
      pending_truth_.push_back(truth_);
      pending_odo_.push_back(odo_);
    }
    deliver(t_ms, e);
  }

  // Exact unicycle with first-order wheel lag (the motors coast after a stop).
  void physics(const Segment& seg) {
    const double dt = 0.001;
    const double target_l = seg.v_m_s - 0.5 * kBase_m * seg.omega_rad_s;
    const double target_r = seg.v_m_s + 0.5 * kBase_m * seg.omega_rad_s;
    const double a = std::exp(-dt / kMotorTau_s);
    const double vl = target_l + (vl_ - target_l) * a;
    const double vr = target_r + (vr_ - target_r) * a;
    const double dl = 0.5 * (vl + vl_) * dt, dr = 0.5 * (vr + vr_) * dt;
    vl_ = vl;
    vr_ = vr;
    wheel_l_m_ += dl;
    wheel_r_m_ += dr;
    const double ds = 0.5 * (dl + dr), dth = (dr - dl) / kBase_m;
    truth_.x += ds * std::cos(truth_.th + 0.5 * dth);
    truth_.y += ds * std::sin(truth_.th + 0.5 * dth);
    truth_.th += dth;
    motors_on_ = seg.v_m_s != 0.0 || seg.omega_rad_s != 0.0;
  }

  void gyro_sample(uint32_t t_ms) {
    fusion::ImuSample s;
    s.time_s = bridge_s(t_ms);
    s.gyro_z_rad_s = (truth_.th - gyro_last_th_) / 0.005 + o_.gyro_bias_rad_s;
    gyro_last_th_ = truth_.th;
    if (gyro_started_) imu_.push(s);
    gyro_started_ = true;
  }

  // The firmware's odometry: whole counts, midpoint integration every 10 ms.
  void sense() {
    const int32_t cl = static_cast<int32_t>(std::floor(wheel_l_m_ * 1000.0 / kMmPerCount));
    const int32_t cr = static_cast<int32_t>(std::floor(wheel_r_m_ * 1000.0 / kMmPerCount));
    const double dl = (cl - counts_l_) * kMmPerCount / 1000.0,
                 dr = (cr - counts_r_) * kMmPerCount / 1000.0;
    counts_l_ = cl;
    counts_r_ = cr;
    const double ds = 0.5 * (dl + dr), dth = (dr - dl) / kBase_m;
    odo_.x += ds * std::cos(odo_.th + 0.5 * dth);
    odo_.y += ds * std::sin(odo_.th + 0.5 * dth);
    odo_.th += dth;
  }

  proto::Telemetry telemetry(uint32_t t_ms, const Segment& seg) {
    const int32_t x_mm = static_cast<int32_t>(std::lround(odo_.x * 1000.0));
    const int32_t y_mm = static_cast<int32_t>(std::lround(odo_.y * 1000.0));
    double turns = odo_.th / (2.0 * kPi);
    turns -= std::floor(turns);
    const uint16_t bam =
        static_cast<uint16_t>(static_cast<uint32_t>(std::lround(turns * 65536.0)) & 0xFFFFu);
    proto::Telemetry t = FakeFirmware::telemetry(t_ms, x_mm, y_mm, bam);
    t.enc_left_counts = counts_l_;
    t.enc_right_counts = counts_r_;
    const int16_t duty = motors_on_ ? 500 : 0;
    t.motor_left_permille =
        seg.omega_rad_s > 0.0 && seg.v_m_s == 0.0 ? static_cast<int16_t>(-duty) : duty;
    t.motor_right_permille = duty;
    history_.push_back(Snapshot{t_ms, x_mm, y_mm, bam});
    if (history_.size() > 4) history_.pop_front();
    return t;
  }

  // The firmware's apply_pose_correction: shift by the correction of the reported snapshot.
  uint8_t apply(const proto::PoseCorrection& c) {
    for (const Snapshot& s : history_) {
      if (s.time_ms != c.time_ms) continue;
      odo_.x += (c.x_mm - s.x_mm) / 1000.0;
      odo_.y += (c.y_mm - s.y_mm) / 1000.0;
      odo_.th += static_cast<uint16_t>(c.heading_bam - s.bam) * (2.0 * kPi / 65536.0);
      history_.clear();
      return static_cast<uint8_t>(Status::Ok);
    }
    return static_cast<uint8_t>(Status::Timeout);
  }

  void deliver(uint32_t t_ms, Error& e) {
    while (!up_.empty() && up_.front().at_ms <= t_ms) {
      const std::vector<uint8_t> b = up_.front().bytes;
      up_.pop_front();
      const bool is_telemetry = parse_frames(b).front().type == proto::MsgType::Telemetry;
      feed(b, t_ms);
      if (is_telemetry) score(e);
    }
    std::vector<uint8_t> tx;
    core_.poll(bridge_s(t_ms), tx);
    if (!tx.empty()) down_.push_back(Msg{t_ms + o_.link_delay_ms, tx});
    while (!down_.empty() && down_.front().at_ms <= t_ms) {
      for (const RxFrame& f : parse_frames(down_.front().bytes)) {
        if (f.type == proto::MsgType::Ping) {
          proto::Pong p;
          p.token = f.as<proto::Ping>().token;
          p.time_ms = t_ms;
          up_.push_back(Msg{t_ms + o_.link_delay_ms, fw_.frame(p)});
        } else if (f.type == proto::MsgType::PoseCorrection) {
          proto::Ack a{};
          a.acked_type = static_cast<uint8_t>(proto::MsgType::PoseCorrection);
          a.acked_seq = f.seq;
          a.result = apply(f.as<proto::PoseCorrection>());
          up_.push_back(Msg{t_ms + o_.link_delay_ms, fw_.frame(a)});
        }
      }
      down_.pop_front();
    }
  }

  void score(Error& e) {
    truth_at_stamp_ = pending_truth_.front();
    odo_at_stamp_ = pending_odo_.front();
    pending_truth_.pop_front();
    pending_odo_.pop_front();
    const mapping::Pose2 f = core_.fused_pose();
    e.max_pos_m =
        std::max(e.max_pos_m, std::hypot(f.x_m - truth_at_stamp_.x, f.y_m - truth_at_stamp_.y));
    e.max_theta_rad = std::max(e.max_theta_rad, std::fabs(wrap(f.theta_rad - truth_at_stamp_.th)));
  }

  Options o_;
  fusion::SimulatedImu imu_;
  BridgeCore core_;
  FakeFirmware fw_;
  std::deque<Msg> up_, down_;
  std::deque<Snapshot> history_;
  std::deque<P> pending_truth_, pending_odo_;
  P truth_, odo_, truth_at_stamp_, odo_at_stamp_;
  double vl_ = 0.0, vr_ = 0.0, wheel_l_m_ = 0.0, wheel_r_m_ = 0.0;
  int32_t counts_l_ = 0, counts_r_ = 0;
  bool motors_on_ = false;
  double gyro_last_th_ = 0.0;
  bool gyro_started_ = false;
};

// About 2 min and 180 m of turns: the fused heading stays on the truth (the firmware's own is
// off by up to a count, 0.018 rad, at any time), the position within millimetres of the truth
// and of the firmware's odometry, and the bias at zero.
TEST(LinkFusion, PerfectInputsGiveThePoseOfTheTruth) {
  Rig rig(Rig::Options{});
  const Rig::Error e = rig.run(drive());
  EXPECT_LT(e.max_theta_rad, 1e-3);
  EXPECT_LT(e.max_pos_m, 0.01);
  EXPECT_LT(e.end_pos_m, e.end_odo_m + 0.005);
  EXPECT_LT(std::fabs(rig.core().ekf().gyro_bias_rad_s()), 1e-6);
  EXPECT_GT(rig.core().stats().rest_intervals, 30u);  // the long rests, not the coasting stops
  EXPECT_LT(rig.core().stats().rest_intervals, 100u);
}

TEST(LinkFusion, PoseCorrectionsDoNotFeedErrorBack) {
  Rig::Options o;
  o.pose_correction_hz = 2.0;
  Rig rig(o);
  const Rig::Error e = rig.run(drive());
  EXPECT_GT(rig.core().stats().pose_corrections_applied, 100u);
  EXPECT_LT(e.max_theta_rad, 1e-3);
  EXPECT_LT(e.max_pos_m, 0.01);
  EXPECT_LT(std::fabs(rig.core().ekf().gyro_bias_rad_s()), 1e-6);
}

// A biased gyro: learnt in the first rest, then held while moving; the heading stays on truth.
TEST(LinkFusion, GyroBiasIsLearntAtRestAndHeldWhileMoving) {
  Rig::Options o;
  o.gyro_bias_rad_s = 0.006;
  o.pose_correction_hz = 2.0;
  Rig rig(o);
  const Rig::Error e = rig.run(drive());
  EXPECT_NEAR(rig.core().ekf().gyro_bias_rad_s(), 0.006, 1e-6);
  EXPECT_LT(e.max_theta_rad, 2e-3);
  EXPECT_LT(e.max_pos_m, 0.01);
}

}  // namespace
}  // namespace hm::link
