// handymap-bridge --check: the board self-test over the serial port, printed as a table.
#pragma once
#include <string>

/// Runs the check on @p port at @p baud, printing progress to stderr and the table to stdout.
/// Returns the program's exit code: 0 every item PASS or SKIP, 7 an item FAILed, 8 the board ran
/// no self-test (no Hello, refused, reset during it, timed out), 3 the port cannot be opened,
/// 130 / 143 on SIGINT / SIGTERM (the board stops on its own when the link goes silent).
int run_board_check(const std::string& port, int baud, double timeout_s);
