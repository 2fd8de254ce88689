/// @file
/// Cortex-M3 binding of the trace replay for qemu's lm3s6965evb: the vector table, a reset
/// handler that sets up .data/.bss and runs hm_trace_replay_main(), and the output function on
/// newlib's rdimon semihosting (write() becomes SYS_WRITE, _exit() becomes SYS_EXIT).
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include "hm/core/assert.hpp"
#include "trace_replay.hpp"

extern "C" {
// Provided by lm3s6965.ld.
extern uint32_t _sidata;
extern uint32_t _sdata;
extern uint32_t _edata;
extern uint32_t _sbss;
extern uint32_t _ebss;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
// newlib rdimon: opens the semihosting stdin/stdout/stderr handles.
void initialise_monitor_handles();
[[noreturn]] void Reset_Handler();
[[noreturn]] void hm_fault_handler();
}

namespace {

using Handler = void (*)();

/// Exceptions 1..15 (the initial stack pointer, entry 0, is written by the linker script).
__attribute__((section(".isr_vector"), used)) const Handler kVectors[15] = {
    Reset_Handler,    hm_fault_handler, hm_fault_handler, hm_fault_handler, hm_fault_handler,
    hm_fault_handler, nullptr,          nullptr,          nullptr,          nullptr,
    hm_fault_handler, hm_fault_handler, nullptr,          hm_fault_handler, hm_fault_handler,
};

void write_str(const char* s) {
  size_t n = 0;
  while (s[n] != '\0') ++n;
  hm_target_write(s, n);
}

}  // namespace

void hm_target_write(const char* text, size_t n) {
  (void)write(1, text, n);
}

namespace hm {
[[noreturn]] void assert_failed(uint16_t id) {
  char line[] = "HM-TRACE assert 0x0000\n";
  for (uint8_t i = 0; i < 4; ++i) {
    const uint8_t nibble = static_cast<uint8_t>((id >> (12u - 4u * i)) & 0xFu);
    line[18 + i] = static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10);
  }
  write_str(line);
  abort();  // semihosting SYS_EXIT with a run-time-error reason: qemu exits with status 1
}
}  // namespace hm

extern "C" void hm_fault_handler() {
  write_str("HM-TRACE fault\n");
  abort();
}

extern "C" void Reset_Handler() {
  const uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  initialise_monitor_handles();
  // qemu maps every _exit() status to 0, so a failing replay leaves through abort() (status 1).
  if (hm_trace_replay_main() != 0) abort();
  _exit(0);
}
