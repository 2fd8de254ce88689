// World names on the command line: resolve_world_path() and suite_world_names() (see world.hpp).
#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "hm/sim/world.hpp"

#if !defined(HM_SIM_WORLDS_DIR) || !defined(HM_SIM_SHARED_WORLDS_DIR)
#error "HM_SIM_WORLDS_DIR and HM_SIM_SHARED_WORLDS_DIR must be defined by the build"
#endif

namespace hm {
namespace sim {

namespace {

bool is_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

}  // namespace

std::string resolve_world_path(const std::string& arg) {
  if (arg.empty() || is_file(arg)) return arg;
  const std::string shared_prefix = "shared/";
  std::string candidate;
  if (arg.compare(0, shared_prefix.size(), shared_prefix) == 0) {
    candidate = std::string(HM_SIM_SHARED_WORLDS_DIR) + "/" + arg.substr(shared_prefix.size());
  } else if (arg.find('/') == std::string::npos) {
    candidate = std::string(HM_SIM_WORLDS_DIR) + "/" + arg;
  } else {
    return arg;
  }
  if (candidate.size() < 5 || candidate.compare(candidate.size() - 5, 5, ".yaml") != 0)
    candidate += ".yaml";
  return is_file(candidate) ? candidate : arg;
}

std::vector<std::string> suite_world_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(HM_SIM_WORLDS_DIR, ec)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace sim
}  // namespace hm
