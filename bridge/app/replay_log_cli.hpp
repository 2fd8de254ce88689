// handymap-bridge --replay-log: a recorded range log mapped without a board.
#pragma once
#include <string>

/// --replay-log: a recorded range log (docs/log-format.md) through the sonar model into a map,
/// exported with a report to out_dir. Returns the program's exit code (2 bad log, 5 export).
int replay_log(const std::string& path, const std::string& out_dir, double cell_mm,
               double sonar_noise_frac);
