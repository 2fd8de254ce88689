/// @file
/// The frontier explorer's summary: filled from each evaluation, the "done" step naming what is
/// left, and the summary as JSON (see explorer.hpp).
#include <cmath>

#include "hm/bridge/mapping/explorer.hpp"

namespace hm::mapping {

namespace {

double round_mm(double m) {
  return std::round(m * 1000.0) / 1000.0;
}

}  // namespace

ExploreStep FrontierExplorer::done_step() {
  ExploreStep s;
  s.done = true;
  std::size_t left[9] = {};
  for (const FrontierReport& f : summary_.frontiers) ++left[static_cast<size_t>(f.state)];
  std::string why;
  for (const FrontierState st :
       {FrontierState::NoViewpoint, FrontierState::Blocked, FrontierState::LookedAt,
        FrontierState::Shallow, FrontierState::GivenUp}) {
    if (left[static_cast<size_t>(st)] == 0) continue;
    why += (why.empty() ? "" : ", ") + std::to_string(left[static_cast<size_t>(st)]) + " " +
           state_name(st);
  }
  s.reason = "exploration done: no reachable frontier left (" +
             std::to_string(summary_.frontiers.size()) + " frontiers" +
             (why.empty() ? "" : ": " + why) + ")";
  summary_.done = true;
  summary_.reason = s.reason;
  return s;
}

void FrontierExplorer::summarise() {
  summary_.frontiers.clear();
  const std::vector<FrontierEval>& ev = search_->evals();
  for (size_t f = 0; f < ev.size() && f < frontiers_.size(); ++f) {
    if (ev[f].state == FrontierState::Small) continue;
    FrontierReport r;
    r.centroid = Point2{(frontiers_[f].centroid_x_cells + 0.5) * res_m_,
                        (frontiers_[f].centroid_y_cells + 0.5) * res_m_};
    r.cells = frontiers_[f].cells.size();
    r.state = ev[f].state;
    r.looked_from_m = ev[f].looked_from_cells < 0.0 ? -1.0 : ev[f].looked_from_cells * res_m_;
    r.tries = ev[f].tries;
    r.approached = ev[f].approached;
    summary_.frontiers.push_back(r);
  }
}

nlohmann::ordered_json summary_json(const ExplorationSummary& s) {
  nlohmann::ordered_json j;
  j["done"] = s.done;
  j["reason"] = s.reason;
  j["plans"] = s.plans;
  j["sweeps"] = s.sweeps;
  j["back_offs"] = s.back_offs;
  j["goals_given_up"] = s.goals_given_up;
  j["narrow_plans"] = s.narrow_plans;
  j["wide_plans"] = s.wide_plans;
  j["approaches"] = s.approaches;
  j["visits"] = s.visits;
  nlohmann::ordered_json left = nlohmann::ordered_json::object();
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const FrontierReport& f : s.frontiers) {
    const char* name = state_name(f.state);
    left[name] = left.value(name, 0) + 1;
    list.push_back({{"x_m", round_mm(f.centroid.x_m)},
                    {"y_m", round_mm(f.centroid.y_m)},
                    {"cells", f.cells},
                    {"state", name},
                    {"looked_from_m", f.looked_from_m < 0.0 ? -1.0 : round_mm(f.looked_from_m)},
                    {"tries", f.tries},
                    {"approached", f.approached}});
  }
  j["left"] = left;
  j["frontiers"] = list;
  return j;
}

}  // namespace hm::mapping
