/// @file
/// Cross-target trace replay: the same firmware core code, fed a deterministic input, must give
/// the same bytes on x86-64, ATmega2560 (simavr) and Cortex-M3 (qemu). The program is
/// firmware-style (C++14, no C++ library, no heap) so that it builds for all three.
#pragma once
#include <stddef.h>
#include <stdint.h>

/// Writes @p n bytes of @p text to the target's result channel: stdout on the host, semihosting
/// on Cortex-M, UDR0 (USART0) on the AVR. Bound per target at link time; cannot fail.
void hm_target_write(const char* text, size_t n);

/// Runs every replay stage and writes one line per stage, "HM-TRACE <stage> <16 hex digits>\n"
/// (FNV-1a 64 of the stage's outputs), then "HM-TRACE total <hex>\n" over all stage hashes and
/// "HM-TRACE end\n". Returns 0 (the exit status of the image).
int hm_trace_replay_main();
