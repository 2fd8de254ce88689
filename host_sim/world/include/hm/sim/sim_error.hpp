// Errors raised by the simulator's loaders (world maps, robot configs).
#pragma once

#include <stdexcept>
#include <string>

namespace hm {
namespace sim {

/// A file the simulator cannot use. what() is "<file>: <problem>"; file() and problem() give the
/// two parts separately so tests and the CLI can match them exactly.
class SimError : public std::runtime_error {
 public:
  /// file: the path as the caller gave it; problem: one sentence, no trailing period.
  SimError(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem), file_(file), problem_(problem) {}
  /// The file the problem is in.
  const std::string& file() const { return file_; }
  /// What is wrong with it.
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

}  // namespace sim
}  // namespace hm
