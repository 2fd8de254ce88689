#include "hm/bridge/live/live_view.hpp"

#include <cmath>
#include <utility>

namespace hm::live {
namespace {

using Json = nlohmann::ordered_json;

/// Metres rounded to 0.1 mm and radians to 1e-4 (keeps the JSON short; far below the map's
/// resolution).
double round4(double v) {
  return std::round(v * 1e4) / 1e4;
}

Json pose_json(const std::optional<mapping::Pose2>& p) {
  if (!p) {
    return nullptr;
  }
  return Json{{"x", round4(p->x_m)}, {"y", round4(p->y_m)}, {"th", round4(p->theta_rad)}};
}

Json points_json(const std::vector<mapping::Point2>& pts, std::size_t from = 0) {
  Json a = Json::array();
  for (std::size_t i = from; i < pts.size(); ++i) {
    a.push_back(Json::array({round4(pts[i].x_m), round4(pts[i].y_m)}));
  }
  return a;
}

double dist_m(const mapping::Point2& a, const mapping::Point2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

}  // namespace

std::string base64_encode(const uint8_t* data, std::size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const uint32_t v = uint32_t(data[i]) << 16 | uint32_t(data[i + 1]) << 8 | data[i + 2];
    out.push_back(kBase64[v >> 18]);
    out.push_back(kBase64[(v >> 12) & 63U]);
    out.push_back(kBase64[(v >> 6) & 63U]);
    out.push_back(kBase64[v & 63U]);
  }
  if (i < n) {
    const bool two = i + 1 < n;
    const uint32_t v = uint32_t(data[i]) << 16 | (two ? uint32_t(data[i + 1]) << 8 : 0U);
    out.push_back(kBase64[v >> 18]);
    out.push_back(kBase64[(v >> 12) & 63U]);
    out.push_back(two ? kBase64[(v >> 6) & 63U] : '=');
    out.push_back('=');
  }
  return out;
}

// ---- LiveView: producer side ----

LiveView::LiveView(const LiveViewConfig& cfg)
    : cfg_(cfg), start_(std::chrono::steady_clock::now()), series_step_s_(cfg.series_min_step_s) {}

double LiveView::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool LiveView::publish_due() {
  const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::steady_clock::now() - start_)
                             .count();
  const double rate_hz = cfg_.publish_rate_hz > 0.0 ? cfg_.publish_rate_hz : 1.0;
  const auto period_ns = static_cast<int64_t>(1e9 / rate_hz);
  int64_t due_ns = next_publish_ns_.load(std::memory_order_relaxed);
  while (now_ns >= due_ns) {
    if (next_publish_ns_.compare_exchange_weak(due_ns, now_ns + period_ns,
                                               std::memory_order_relaxed)) {
      return true;
    }
  }
  return false;
}

void LiveView::publish_map(const mapping::GlobalMap& map) {
  MapCopy copy;
  copy.resolution_m = map.resolution_m();
  copy.ox = map.origin_x();
  copy.oy = map.origin_y();
  copy.w = map.width();
  copy.h = map.height();
  copy.cells.resize(std::size_t(int64_t(copy.w) * copy.h));
  const mapping::ClassGridView classes = map.class_view();
  std::size_t i = 0;
  for (int32_t y = 0; y < copy.h; ++y) {
    for (int32_t x = 0; x < copy.w; ++x, ++i) {
      const uint8_t code = map.count_code(mapping::Cell{copy.ox + x, copy.oy + y});
      copy.cells[i] = uint8_t((classes.cells[i] & 3U) | (code & 15U) << 2);
    }
  }
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.map = std::move(copy);
}

void LiveView::publish_pose(const mapping::Pose2& estimate, const mapping::Pose2* truth) {
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.pose = estimate;
  const mapping::Point2 e{estimate.x_m, estimate.y_m};
  if ((!have_last_est_ || dist_m(e, last_est_) >= cfg_.trajectory_min_step_m) &&
      est_points_ < cfg_.max_trajectory_points) {
    pending_.traj_add.push_back(e);
    last_est_ = e;
    have_last_est_ = true;
    ++est_points_;
  }
  if (truth == nullptr) {
    return;
  }
  pending_.truth = *truth;
  const mapping::Point2 t{truth->x_m, truth->y_m};
  if ((!have_last_truth_ || dist_m(t, last_truth_) >= cfg_.trajectory_min_step_m) &&
      truth_points_ < cfg_.max_trajectory_points) {
    pending_.truth_traj_add.push_back(t);
    last_truth_ = t;
    have_last_truth_ = true;
    ++truth_points_;
  }
}

void LiveView::publish_trajectory_points(const std::vector<mapping::Point2>& estimate) {
  std::lock_guard<std::mutex> lk(pending_mutex_);
  for (const mapping::Point2& e : estimate) {
    if ((!have_last_est_ || dist_m(e, last_est_) >= cfg_.trajectory_min_step_m) &&
        est_points_ < cfg_.max_trajectory_points) {
      pending_.traj_add.push_back(e);
      last_est_ = e;
      have_last_est_ = true;
      ++est_points_;
    }
  }
}

void LiveView::publish_frontiers(const std::vector<mapping::Frontier>& frontiers) {
  FrontierCopy copy;
  for (const mapping::Frontier& f : frontiers) {
    for (const mapping::Cell& c : f.cells) {
      copy.cells.push_back(c.x);
      copy.cells.push_back(c.y);
    }
    copy.centroids.push_back(f.centroid_x_cells);
    copy.centroids.push_back(f.centroid_y_cells);
    copy.centroids.push_back(static_cast<double>(f.cells.size()));
  }
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.frontiers = std::move(copy);
}

void LiveView::publish_path(const std::vector<mapping::Point2>& waypoints) {
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.path = waypoints;
}

void LiveView::publish_stats(const nlohmann::ordered_json& stats) {
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.stats = stats;
}

// ---- LiveView: consumer side ----

bool LiveView::tick() {
  Pending p;
  {
    std::lock_guard<std::mutex> lk(pending_mutex_);
    std::swap(p, pending_);
  }
  std::lock_guard<std::mutex> lk(state_mutex_);
  if (shut_down_) {
    return false;
  }
  Json d = Json::object();
  d["type"] = "delta";
  d["seq"] = seq_ + 1;
  d["t_s"] = std::round(elapsed_s() * 1000.0) / 1000.0;
  bool changed = false;
  bool resync = false;

  if (p.map) {
    MapCopy& m = *p.map;
    const MapCopy& old = map_;
    const bool old_inside =
        old.w == 0 || (old.ox >= m.ox && old.oy >= m.oy && old.ox + old.w <= m.ox + m.w &&
                       old.oy + old.h <= m.oy + m.h);
    Json cells = Json::array();
    std::size_t n_changed = 0;
    std::size_t known = 0;
    std::size_t counted = 0;
    std::size_t i = 0;
    for (int32_t y = 0; y < m.h; ++y) {
      const int32_t gy = m.oy + y;
      for (int32_t x = 0; x < m.w; ++x, ++i) {
        const int32_t gx = m.ox + x;
        const uint8_t v = m.cells[i];
        known += (v & 3U) != 0 ? 1U : 0U;
        counted += (v >> 2) != 0 ? 1U : 0U;
        uint8_t before = 0;
        if (gx >= old.ox && gy >= old.oy && gx < old.ox + old.w && gy < old.oy + old.h) {
          before = old.cells[std::size_t(int64_t(gy - old.oy) * old.w + (gx - old.ox))];
        }
        if (v != before) {
          ++n_changed;
          if (n_changed <= cfg_.max_delta_cells) {
            cells.push_back(gx);
            cells.push_back(gy);
            cells.push_back(v);
          }
        }
      }
    }
    const bool geom_changed = m.ox != old.ox || m.oy != old.oy || m.w != old.w || m.h != old.h ||
                              m.resolution_m != old.resolution_m;
    if (!old_inside || n_changed > cfg_.max_delta_cells || m.resolution_m != old.resolution_m) {
      resync = true;
    }
    if (n_changed > 0 || geom_changed) {
      changed = true;
      d["geom"] = Json{{"ox", m.ox}, {"oy", m.oy}, {"w", m.w}, {"h", m.h}};
      d["cells"] = std::move(cells);
    }
    map_ = std::move(m);
    known_cells_ = known;
    counted_cells_ = counted;
  }
  if (p.pose) {
    pose_ = p.pose;
    d["pose"] = pose_json(pose_);
    changed = true;
  }
  if (p.truth) {
    truth_ = p.truth;
    d["truth"] = pose_json(truth_);
    changed = true;
  }
  if (!p.traj_add.empty()) {
    d["traj_add"] = points_json(p.traj_add);
    traj_.insert(traj_.end(), p.traj_add.begin(), p.traj_add.end());
  }
  if (!p.truth_traj_add.empty()) {
    d["truth_traj_add"] = points_json(p.truth_traj_add);
    truth_traj_.insert(truth_traj_.end(), p.truth_traj_add.begin(), p.truth_traj_add.end());
  }
  if (p.frontiers) {
    frontiers_ = std::move(*p.frontiers);
    d["frontiers"] = Json{{"cells", frontiers_.cells}, {"centroids", frontiers_.centroids}};
    changed = true;
  }
  if (p.path) {
    path_ = std::move(*p.path);
    d["path"] = points_json(path_);
    changed = true;
  }
  if (p.stats) {
    stats_ = std::move(*p.stats);
    d["stats"] = stats_;
    changed = true;
  }
  if (p.sample) {
    const double t_s = p.sample->first >= 0.0 ? p.sample->first : elapsed_s();
    d["series_tail"] = series_tail(add_series_point(t_s, std::move(p.sample->second)));
    changed = true;
  }
  if (!changed) {
    return false;
  }
  ++seq_;
  const std::string msg = resync ? std::string() : d.dump();
  std::vector<std::weak_ptr<Subscription>> alive;
  for (const std::weak_ptr<Subscription>& w : subscribers_) {
    const std::shared_ptr<Subscription> s = w.lock();
    if (!s) {
      continue;
    }
    alive.push_back(w);
    if (s->need_snapshot_) {
      continue;  // its snapshot will be built from the new state
    }
    if (resync || s->queue_.size() >= cfg_.client_queue_events) {
      s->queue_.clear();
      s->need_snapshot_ = true;
      s->resyncs_ += resync ? 0U : 1U;
      continue;
    }
    s->queue_.push_back(msg);
  }
  subscribers_ = std::move(alive);
  state_cv_.notify_all();
  return true;
}

std::string LiveView::snapshot_json() const {
  std::lock_guard<std::mutex> lk(state_mutex_);
  return snapshot_locked();
}

std::string LiveView::snapshot_locked() const {
  Json s = Json::object();
  s["type"] = "snapshot";
  s["seq"] = seq_;
  s["t_s"] = std::round(elapsed_s() * 1000.0) / 1000.0;
  s["map"] = Json{{"res_m", map_.resolution_m},
                  {"ox", map_.ox},
                  {"oy", map_.oy},
                  {"w", map_.w},
                  {"h", map_.h},
                  {"cells", base64_encode(map_.cells.data(), map_.cells.size())}};
  s["pose"] = pose_json(pose_);
  s["truth"] = pose_json(truth_);
  s["traj"] = points_json(traj_);
  s["truth_traj"] = points_json(truth_traj_);
  s["frontiers"] = Json{{"cells", frontiers_.cells}, {"centroids", frontiers_.centroids}};
  s["path"] = points_json(path_);
  s["stats"] = stats_;
  s["series"] = series_;
  return s.dump();
}

uint64_t LiveView::seq() const {
  std::lock_guard<std::mutex> lk(state_mutex_);
  return seq_;
}

std::shared_ptr<Subscription> LiveView::subscribe() {
  std::shared_ptr<Subscription> s(new Subscription(*this));
  std::lock_guard<std::mutex> lk(state_mutex_);
  subscribers_.push_back(s);
  return s;
}

std::size_t LiveView::subscriber_count() const {
  std::lock_guard<std::mutex> lk(state_mutex_);
  std::size_t n = 0;
  for (const std::weak_ptr<Subscription>& w : subscribers_) {
    n += w.expired() ? 0U : 1U;
  }
  return n;
}

void LiveView::shutdown() {
  std::lock_guard<std::mutex> lk(state_mutex_);
  shut_down_ = true;
  state_cv_.notify_all();
}

std::size_t LiveView::known_cells() const {
  std::lock_guard<std::mutex> lk(state_mutex_);
  return known_cells_;
}

std::size_t LiveView::counted_cells() const {
  std::lock_guard<std::mutex> lk(state_mutex_);
  return counted_cells_;
}

}  // namespace hm::live

// Design notes.
// - Map deltas are found by comparing whole copies rather than by draining GlobalMap's class-change
//   log: that log has exactly one consumer (the explorer's incremental frontier tracker), and a
//   copy also covers the HIMM counts layer, which has no change log. Copy and comparison are
//   O(cells) per publish: 0.1 ms for a 200 x 200 map, at a few hertz.
// - A delta that changed more than max_delta_cells cells, or a map that shrank or moved (another
//   map object), is not encoded at all: every subscriber is switched to a snapshot instead.
