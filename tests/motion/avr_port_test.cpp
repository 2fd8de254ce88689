// The AVR port (mcu/ports/avr) on emulated ATmega2560 and ATmega328P (libsimavr): a probe
// firmware measures three echoes and reads the encoders while a small harness drives the echo
// and encoder pins with known timings. Both programs are built here from the sources in the
// tree; the test is skipped when avr-g++, gcc or libsimavr are not installed.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace {

// Firmware: board_init, three HC-SR04 measurements on sensor 0, then the encoder counters.
const char* const kProbeFirmware = R"FW(
#include <avr/interrupt.h>
#include <avr/sleep.h>
#include "hm/core/config.hpp"
#include "hm/core/hcsr04.hpp"
#include "hm/hal/hal.hpp"
static void put_s(const char* s) { while (*s) { const uint8_t c = static_cast<uint8_t>(*s++); while (hm::hal::uart_write(&c, 1) == 0) {} } }
static void put_i(int32_t v) { char b[12]; int n = 0; uint32_t u = v < 0 ? static_cast<uint32_t>(-v) : static_cast<uint32_t>(v);
  do { b[n++] = static_cast<char>('0' + u % 10u); u /= 10u; } while (u); if (v < 0) b[n++] = '-';
  while (n) { const uint8_t c = static_cast<uint8_t>(b[--n]); while (hm::hal::uart_write(&c, 1) == 0) {} } }
int main() {
  hm::hal::board_init();
  const hm::Hcsr04Params p{hm::kHcsr04Defaults, hm::sound_speed_from_temp(200)};
  hm::Hcsr04 s;
  s.init(0);
  put_s("R");
  for (int k = 0; k < 3; ++k) {
    s.fire(hm::hal::time_us());
    while (!s.done()) {
      hm::hal::SonarEdge e;
      while (hm::hal::sonar_take_edge(&e)) if (e.sensor == 0) s.on_edge(e, p);
      s.poll(hm::hal::time_us(), p);
    }
    hm::SonarReading r;
    s.take(&r);
    put_s(" "); put_i(static_cast<int32_t>(r.echo_us)); put_s(" "); put_i(r.range_mm);
    const uint32_t t = hm::hal::time_us();
    while (hm::hal::time_us() - t < 5000) {}
  }
  while (hm::hal::time_ms() < 200) {}
  const uint32_t ms = hm::hal::time_ms();
  hm::hal::EncoderCounts c;
  hm::hal::encoder_read(&c);
  put_s(" "); put_i(static_cast<int16_t>(c.left)); put_s(" "); put_i(static_cast<int16_t>(c.right));
  put_s(" "); put_i(c.invalid); put_s(" "); put_i(hm::hal::stack_free_bytes() > 0 ? 1 : 0);
  put_s(" "); put_i(static_cast<int32_t>(ms)); put_s("\n");
  while (hm::hal::uart_tx_free() < HM_CFG_UART_TX_BYTES) {}
  const uint32_t t = hm::hal::time_us();
  while (hm::hal::time_us() - t < 2000) {}
  cli();
  sleep_mode();
}
)FW";

// Harness: argv = elf mcu trig_port echo_port echo_bit enc_port la lb ra rb. Answers each trigger
// fall with a 450 us delay and an echo of 5824, 11648, 1000 us; from 60 ms steps the encoders
// 400 Gray steps (left forward, right backward) every 100 us, starting from the pulled-up idle
// state 11; prints the UART output.
const char* const kHarness = R"HX(
#include <stdio.h>
#include <stdlib.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_cycle_timers.h>
static avr_t* avr; static avr_irq_t *echo, *la, *lb, *ra, *rb;
static const int widths[] = {5824, 11648, 1000}; static int shot = 0, step = 0;
static const int gray[4] = {0, 1, 3, 2};
static avr_cycle_count_t fall(avr_t* a, avr_cycle_count_t w, void* p) { (void)a; (void)w; (void)p; avr_raise_irq(echo, 0); return 0; }
static avr_cycle_count_t rise(avr_t* a, avr_cycle_count_t w, void* p) { (void)a; (void)w; (void)p;
  avr_raise_irq(echo, 1); avr_cycle_timer_register_usec(avr, widths[shot++ % 3], fall, NULL); return 0; }
static void trig(avr_irq_t* irq, uint32_t v, void* p) { (void)irq; (void)p; static uint32_t last = 0;
  if (last && !v) avr_cycle_timer_register_usec(avr, 450, rise, NULL); last = v; }
static avr_cycle_count_t enc(avr_t* a, avr_cycle_count_t w, void* p) { (void)a; (void)p;
  if (step >= 400) return 0; ++step;
  const int gl = gray[(2 + step) & 3], gr = gray[(2 - step) & 3];  /* idle 11 (pull-ups) is gray[2] */
  avr_raise_irq(la, (gl >> 1) & 1); avr_raise_irq(lb, gl & 1); avr_raise_irq(ra, (gr >> 1) & 1); avr_raise_irq(rb, gr & 1);
  return w + 1600; }
static void uart_out(avr_irq_t* irq, uint32_t v, void* p) { (void)irq; (void)p; putchar((int)v); }
static avr_irq_t* pin(char port, const char* bit) { return avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), atoi(bit)); }
int main(int argc, char** argv) {
  if (argc < 11) return 2;
  elf_firmware_t f = {{0}};
  if (elf_read_firmware(argv[1], &f)) return 3;
  avr = avr_make_mcu_by_name(argv[2]);
  if (!avr) return 4;
  avr_init(avr); f.frequency = 16000000; avr_load_firmware(avr, &f);
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags); flags &= ~AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out, NULL);
  avr_irq_register_notify(pin(argv[3][0], argv[3] + 1), trig, NULL);
  echo = pin(argv[4][0], argv[4] + 1);
  la = pin(argv[5][0], argv[5] + 1); lb = pin(argv[6][0], argv[6] + 1);
  ra = pin(argv[7][0], argv[7] + 1); rb = pin(argv[8][0], argv[8] + 1);
  avr_cycle_timer_register_usec(avr, 60000, enc, NULL);
  int state = cpu_Running;
  for (long i = 0; i < 200000000L && state != cpu_Done && state != cpu_Crashed; ++i) state = avr_run(avr);
  fflush(stdout);
  return state == cpu_Done ? 0 : 5;
}
)HX";

bool have(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  pclose(p);
  return out;
}

struct Board {
  const char* name;
  const char* mcu;
  const char* pins[6];  // trigger, echo, left A, left B, right A, right B as "<port><bit>"
  bool quadrature;      // HM_CFG_ENCODER_QUADRATURE of the board
};

class AvrPort : public ::testing::TestWithParam<Board> {};

TEST_P(AvrPort, EchoTimingAndEncodersOnEmulatedMcu) {
  if (!have("avr-g++") || !have("gcc") || !std::ifstream("/usr/include/simavr/sim_avr.h").good()) {
    GTEST_SKIP() << "avr-g++, gcc or libsimavr headers not installed";
  }
  const Board b = GetParam();
  const std::string src = HM_SOURCE_DIR;
  const std::string dir = std::string(HM_BIN_DIR) + "/avr_port_test_" + b.name;
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/probe.cpp") << kProbeFirmware;
  std::ofstream(dir + "/harness.c") << kHarness;
  const std::string inc = " -I" + src + "/mcu/core/include -I" + src + "/mcu/hal/include -I" + src +
                          "/mcu/boards/" + b.name + " -I" + src + "/mcu/ports/avr -I" + src +
                          "/shared/include ";
  const std::string fw =
      "avr-g++ -mmcu=" + std::string(b.mcu) +
      " -DF_CPU=16000000UL -Os -std=gnu++14 -fno-exceptions -fno-rtti -fno-threadsafe-statics"
      " -ffunction-sections -fdata-sections -Wl,--gc-sections" +
      inc + dir + "/probe.cpp " + src + "/mcu/ports/avr/*.cpp " + src +
      "/mcu/core/src/hcsr04.cpp " + src + "/mcu/core/src/fixed.cpp -o " + dir + "/probe.elf";
  ASSERT_EQ(std::system(fw.c_str()), 0) << fw;
  const std::string hx = "gcc -O1 " + dir + "/harness.c -o " + dir + "/harness -lsimavr -lelf";
  if (std::system(hx.c_str()) != 0) GTEST_SKIP() << "cannot link libsimavr";
  std::ostringstream cmd;
  cmd << dir << "/harness " << dir << "/probe.elf " << b.mcu;
  for (const char* p : b.pins) cmd << " " << p;
  cmd << " x x";
  const std::string out = run_capture(cmd.str());
  std::istringstream in(
      out.substr(out.find('R') == std::string::npos ? out.size() : out.find('R') + 1));
  long e[3], r[3], left = 0, right = 0, invalid = -1, stack_ok = 0, ms = 0;
  for (int i = 0; i < 3; ++i) in >> e[i] >> r[i];
  in >> left >> right >> invalid >> stack_ok >> ms;
  ASSERT_FALSE(in.fail()) << "firmware output: " << out;
  const long widths[3] = {5824, 11648, 1000};
  for (int i = 0; i < 3; ++i) {
    // Each edge's stamp carries the pin-change interrupt latency (other interrupts or a
    // critical section may be running): the width is within 10 us.
    EXPECT_NEAR(static_cast<double>(e[i]), static_cast<double>(widths[i]), 10.0) << i;
    EXPECT_NEAR(static_cast<double>(r[i]), static_cast<double>(widths[i]) * 343.42e-3 / 2, 2.5)
        << i;
  }
  if (b.quadrature) {
    EXPECT_EQ(left, 400);  // every Gray step counts, with its direction
    EXPECT_EQ(right, -400);
  } else {
    // Single channel: one count per edge of A (200 in 400 Gray steps); the direction comes from
    // the last motor command, and the probe never drove the motors (forward).
    EXPECT_EQ(left, 200);
    EXPECT_EQ(right, 200);
  }
  EXPECT_EQ(invalid, 0);
  EXPECT_EQ(stack_ok, 1);
  EXPECT_EQ(ms, 200);
}

INSTANTIATE_TEST_SUITE_P(
    Boards, AvrPort,
    ::testing::Values(Board{"mega2560", "atmega2560", {"A0", "B0", "D0", "D1", "D2", "D3"}, true},
                      Board{"uno", "atmega328p", {"B0", "C3", "D2", "D4", "D3", "D7"}, false}),
    [](const ::testing::TestParamInfo<Board>& i) { return std::string(i.param.name); });

}  // namespace
