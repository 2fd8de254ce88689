/// @file
/// LiveView: the thread-safe hub between the loops that own the map (BridgeCore in handymap-bridge,
/// the lockstep runner in handymap-sim) and the browsers watching them (LiveServer).
///
/// Producers call publish_*() from their own loop. Each call copies what it is given into a
/// "pending" slot under a mutex held only for a swap or a push_back, so a producer never waits for
/// a client, a socket or an encoder. The consumer (LiveServer's event thread) calls tick() a few
/// times per second: tick() moves the pending slot into the published state, computes what
/// changed (map cells by comparison with the last published copy, appended trajectory points,
/// replaced frontiers/path/stats), encodes it once as a JSON "delta" with the next sequence number,
/// and appends it to every subscriber's bounded queue. A subscriber whose queue is full is reset to
/// a "resync" marker: its next message is a fresh full snapshot, so a slow or vanished browser
/// costs one bounded queue and never grows memory or slows the producer.
///
/// Wire format (all coordinates in the map frame; cells are global map cells, see cell.hpp):
///   snapshot: {"type":"snapshot","seq":S,"t_s":..,"map":{"res_m","ox","oy","w","h","cells"},
///              "pose":{..}|null,"truth":{..}|null,"traj":[[x,y],..],"truth_traj":[[x,y],..],
///              "frontiers":{"cells":[x,y,..],"centroids":[[cx,cy,n],..]},"path":[[x,y],..],
///              "stats":{..},"series":[{"t":..,"known_cells":..,<sample values>},..]}
///             map.cells = base64 of w*h bytes, row-major, row 0 = lowest y; each byte =
///             class (bits 0-1: 0 unknown, 1 free, 2 occupied) | HIMM code << 2 (bits 2-5:
///             0 never observed, k+1 = count k).
///   delta:    {"type":"delta","seq":S,"t_s":..,"geom":{"ox","oy","w","h"},"cells":[x,y,v,..],
///              "pose":..,"truth":..,"traj_add":[[x,y],..],"truth_traj_add":[[x,y],..],
///              and "frontiers"/"path"/"stats" only when they were republished, "series_tail":
///              {"from":I,"points":[..]} when the time series changed: keep its first I points and
///              append these}
///             The snapshot with seq S already contains every delta <= S; a client applies delta
///             S+1 next and treats any other number as a gap (refetch a snapshot).
///   series:   the page's time plots, one point per series_min_step_s of the producer's clock
///             (at most max_series_points: when full, every other point is dropped and the step
///             doubles); its last point always follows the latest sample.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::live {

/// Tuning of a LiveView.
struct LiveViewConfig {
  double publish_rate_hz = 8.0;          ///< publish_due() is true at most this often (wall clock)
  std::size_t client_queue_events = 32;  ///< deltas a subscriber may fall behind before a resync
  std::size_t max_delta_cells = 50000;   ///< a larger map change is sent as a resync (snapshot)
  std::size_t max_trajectory_points = 50000;  ///< per trajectory; later points are not kept
  double trajectory_min_step_m = 0.01;  ///< a pose closer than this to the last point is not added
  std::size_t max_series_points = 720;  ///< time-series points kept (thinned by 2 when full)
  double series_min_step_s = 0.5;       ///< initial spacing of the time-series points, s
};

class LiveView;

/// One browser's event stream: a bounded queue of encoded messages filled by LiveView::tick().
class Subscription {
 public:
  /// Next message to send (a delta, or a full snapshot after an overflow or as the first message),
  /// waiting at most timeout. Returns nullopt on timeout or once the view is shut down (closed()).
  std::optional<std::string> next(std::chrono::milliseconds timeout);
  /// True once LiveView::shutdown() was called.
  bool closed() const;
  /// Times this subscriber's queue overflowed and was reset to a snapshot.
  uint64_t resyncs() const;

 private:
  friend class LiveView;
  explicit Subscription(LiveView& view) : view_(view) {}

  LiveView& view_;
  std::deque<std::string> queue_;  ///< guarded by LiveView::state_mutex_
  bool need_snapshot_ = true;      ///< guarded by LiveView::state_mutex_
  uint64_t resyncs_ = 0;           ///< guarded by LiveView::state_mutex_
};

/// Thread-safe hub (see the file comment). Any number of producer threads may call publish_*();
/// tick(), snapshot_json() and subscribe() are called by the server threads.
class LiveView {
 public:
  /// Creates an empty view (no map, no pose, seq 0).
  explicit LiveView(const LiveViewConfig& cfg = LiveViewConfig{});
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // ---- producer side (never blocks on clients) ----
  /// Wall-clock rate limiter for producers that run much faster than a browser needs: true at most
  /// publish_rate_hz times per second (the first call is true). Thread-safe, lock-free.
  bool publish_due();
  /// Copies both layers of map (classes and HIMM codes over its whole allocation) for the next
  /// tick. Cost: O(width * height) in the caller's thread, two byte copies per cell.
  void publish_map(const mapping::GlobalMap& map);
  /// Sets the estimated pose (map frame, m / rad) and, in simulation, the true pose (null = none),
  /// appending each to its trajectory when it moved at least trajectory_min_step_m.
  void publish_pose(const mapping::Pose2& estimate, const mapping::Pose2* truth = nullptr);
  /// Appends points (map frame, m) to the estimated trajectory without moving the robot marker,
  /// thinned like publish_pose(): for producers that record poses faster than publish_due() allows
  /// (e.g. BridgeCore::trajectory() at the telemetry rate).
  void publish_trajectory_points(const std::vector<mapping::Point2>& estimate);
  /// Replaces the current frontiers (global cells).
  void publish_frontiers(const std::vector<mapping::Frontier>& frontiers);
  /// Replaces the planned path (waypoints, world m; empty = none).
  void publish_path(const std::vector<mapping::Point2>& waypoints);
  /// Replaces the statistics table (a flat or nested JSON object; shown as key/value rows).
  void publish_stats(const nlohmann::ordered_json& stats);
  /// Sets the next time-series sample: t_s on the producer's clock (simulated s in handymap-sim;
  /// < 0 = wall s since this view was made) and named numbers (an object, e.g. coverage,
  /// link_errors, pose_error_m; absent = not measured). tick() adds "t" and "known_cells" (of the
  /// published map) and appends the point, or replaces the last one when less than the current
  /// step has passed since the one before; a t_s earlier than the last point restarts the series.
  void publish_sample(double t_s, const nlohmann::ordered_json& values);

  // ---- consumer side ----
  /// Moves what was published since the last tick into the state and, when anything changed,
  /// produces delta seq() + 1 for every subscriber. Returns true when a delta was produced.
  bool tick();
  /// Full state as a snapshot message (see the file comment).
  std::string snapshot_json() const;
  /// Sequence number of the last delta (0 before the first).
  uint64_t seq() const;
  /// Registers a subscriber; its first message is a snapshot, then every delta after it.
  std::shared_ptr<Subscription> subscribe();
  /// Number of live subscribers.
  std::size_t subscriber_count() const;
  /// Wakes every subscriber; from now on Subscription::next() returns nullopt.
  void shutdown();
  /// Counts of known cells (class Free or Occupied) and observed HIMM cells in the published
  /// state.
  std::size_t known_cells() const;
  std::size_t counted_cells() const;

 private:
  friend class Subscription;

  struct MapCopy {
    double resolution_m = 0.05;
    int32_t ox = 0;
    int32_t oy = 0;
    int32_t w = 0;
    int32_t h = 0;
    std::vector<uint8_t> cells;  ///< class | code << 2, row-major, row 0 = lowest y
  };
  struct FrontierCopy {
    std::vector<int32_t> cells;     ///< x, y, x, y, ...
    std::vector<double> centroids;  ///< cx, cy, n, ...
  };
  struct Pending {
    std::optional<MapCopy> map;
    std::optional<mapping::Pose2> pose;
    std::optional<mapping::Pose2> truth;
    std::vector<mapping::Point2> traj_add;
    std::vector<mapping::Point2> truth_traj_add;
    std::optional<FrontierCopy> frontiers;
    std::optional<std::vector<mapping::Point2>> path;
    std::optional<nlohmann::ordered_json> stats;
    std::optional<std::pair<double, nlohmann::ordered_json>> sample;
  };

  std::string snapshot_locked() const;
  double elapsed_s() const;
  /// Adds sample (t_s, values) to series_ (state_mutex_ held); returns the first index changed.
  std::size_t add_series_point(double t_s, nlohmann::ordered_json values);
  /// {"from": from, "points": series_[from..]} (state_mutex_ held).
  nlohmann::ordered_json series_tail(std::size_t from) const;

  const LiveViewConfig cfg_;
  const std::chrono::steady_clock::time_point start_;
  std::atomic<int64_t> next_publish_ns_{0};

  // producer side
  mutable std::mutex pending_mutex_;
  Pending pending_;
  bool have_last_est_ = false;  ///< guarded by pending_mutex_
  mapping::Point2 last_est_;
  bool have_last_truth_ = false;
  mapping::Point2 last_truth_;
  std::size_t est_points_ = 0;  ///< points accepted so far (capped)
  std::size_t truth_points_ = 0;

  // published state
  mutable std::mutex state_mutex_;
  std::condition_variable state_cv_;
  uint64_t seq_ = 0;
  bool shut_down_ = false;
  MapCopy map_;
  std::size_t known_cells_ = 0;
  std::size_t counted_cells_ = 0;
  std::optional<mapping::Pose2> pose_;
  std::optional<mapping::Pose2> truth_;
  std::vector<mapping::Point2> traj_;
  std::vector<mapping::Point2> truth_traj_;
  FrontierCopy frontiers_;
  std::vector<mapping::Point2> path_;
  nlohmann::ordered_json stats_ = nlohmann::ordered_json::object();
  std::vector<nlohmann::ordered_json> series_;  ///< points {"t", "known_cells", values...}
  double series_step_s_ = 0.0;                  ///< current spacing (set in the constructor)
  std::vector<std::weak_ptr<Subscription>> subscribers_;
};

/// Standard base64 (RFC 4648, with '=' padding) of n bytes.
std::string base64_encode(const uint8_t* data, std::size_t n);

}  // namespace hm::live
