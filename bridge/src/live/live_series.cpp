// LiveView's time series (the page's small plots): the producer's samples, thinned to a bounded
// number of points (live_view.hpp, "series").
#include "hm/bridge/live/live_view.hpp"

#include <cmath>
#include <utility>

namespace hm::live {
namespace {

using Json = nlohmann::ordered_json;

}  // namespace

void LiveView::publish_sample(double t_s, const nlohmann::ordered_json& values) {
  std::lock_guard<std::mutex> lk(pending_mutex_);
  pending_.sample = std::make_pair(t_s, values);
}

std::size_t LiveView::add_series_point(double t_s, Json values) {
  Json point = Json::object();
  point["t"] = std::round(t_s * 1000.0) / 1000.0;
  point["known_cells"] = known_cells_;
  if (values.is_object()) {
    for (auto it = values.begin(); it != values.end(); ++it) {
      point[it.key()] = std::move(it.value());
    }
  }
  const double t = point["t"].get<double>();
  const std::size_t n = series_.size();
  if (n > 0 && t < series_.back()["t"].get<double>()) {  // another clock: start over
    series_.clear();
    series_step_s_ = cfg_.series_min_step_s;
    series_.push_back(std::move(point));
    return 0;
  }
  if (n >= 2 && t - series_[n - 2]["t"].get<double>() < series_step_s_) {
    series_.back() = std::move(point);  // the last point follows the latest sample
    return n - 1;
  }
  series_.push_back(std::move(point));
  if (series_.size() <= cfg_.max_series_points || cfg_.max_series_points < 4) {
    return series_.size() - 1;
  }
  std::vector<Json> kept;
  kept.reserve(series_.size() / 2 + 1);
  for (std::size_t i = 0; i + 1 < series_.size(); i += 2) {
    kept.push_back(std::move(series_[i]));
  }
  kept.push_back(std::move(series_.back()));
  series_ = std::move(kept);
  series_step_s_ *= 2.0;
  return 0;
}

Json LiveView::series_tail(std::size_t from) const {
  Json points = Json::array();
  for (std::size_t i = from; i < series_.size(); ++i) {
    points.push_back(series_[i]);
  }
  return Json{{"from", from}, {"points", std::move(points)}};
}

}  // namespace hm::live

// Rationale
// - Thinning by two when full keeps the plot's whole history at an even spacing in bounded memory
//   (max_series_points), where a ring would forget the start of the run; the step doubles with it
//   so the series fills again at the same rate.
// - The last point follows the latest sample between steps, so the plot's "now" always matches the
//   panels, and the final sample (the run's report) is the last point.
