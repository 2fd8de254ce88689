// The board self-test in the app (HM_CFG_APP_SELFTEST): the Mode that starts or ends it, its step
// in the control tick, its report. The test itself is mcu/core/self_test.
#include <string.h>

#include "app_state.hpp"
#include "hm/hal/adc.hpp"

#if HM_CFG_APP_SELFTEST

namespace hm {
namespace app {

void self_test_on_mode(uint8_t mode) {
  App& a = g_app;
  if (mode == static_cast<uint8_t>(proto::RobotMode::SelfTest)) {
    // (Re)start the test; a repeated Mode (a retransmission) does not restart a running one.
    if (!a.self_test.running()) a.self_test.start(a.now_ms);
    a.self_test_report_due = false;
  } else {
    a.self_test.abort();
  }
}

bool self_test_control(uint32_t now_ms, const BehaviourInputs& in, MotorCmd* m) {
  App& a = g_app;
  const bool active = a.robot_mode == static_cast<uint8_t>(proto::RobotMode::SelfTest);
  if (active) {
    const uint16_t adc[SelfTest::kAdcInputs] = {in.light_left_adc, in.light_right_adc,
                                                hal::adc_get(hal::AdcChannel::Ground)};
    *m = a.self_test.step(now_ms, a.enc.total(), adc);
    if (a.self_test.phase() == SelfTestPhase::Done) {
      a.robot_mode = static_cast<uint8_t>(proto::RobotMode::Idle);
      a.self_test_report_due = true;
    }
  }
  send_self_test_report_if_due();
  return active;
}

// noinline: the report (up to 118 B) lives on the stack only while it is sent, not in the
// caller's frame for the whole control task.
__attribute__((noinline)) void send_self_test_report_if_due() {
  App& a = g_app;
  if (!a.self_test_report_due || !link_has_room()) return;
  static_assert(kSonarCount <= proto::SelfTestReport::kMaxSonars, "report holds every sonar");
  proto::SelfTestReport r;
  memset(&r, 0, sizeof(r));
  r.flags = kEncoderQuadrature ? proto::kSelfTestQuadrature : 0;
  for (uint8_t w = 0; w < 2; ++w) {
    const SelfTestRun run = a.self_test.run(w);
    r.run_counts[w][0] = run.left_counts;
    r.run_counts[w][1] = run.right_counts;
  }
  for (uint8_t c = 0; c < SelfTest::kAdcInputs; ++c) {
    r.adc_min_counts[c] = a.self_test.adc_min_counts(c);
    r.adc_max_counts[c] = a.self_test.adc_max_counts(c);
  }
  r.count = a.self_test.sonar_count();
  for (uint8_t i = 0; i < r.count; ++i) {
    const SelfTestSonarStats& st = a.self_test.sonar(i);
    r.sonars[i].pings = st.pings;
    r.sonars[i].echoes = st.echoes;
    r.sonars[i].min_mm = st.echoes != 0 ? st.min_mm : 0;
    r.sonars[i].max_mm = st.max_mm;
  }
  if (link_send(r)) a.self_test_report_due = false;
}

}  // namespace app
}  // namespace hm

#endif  // HM_CFG_APP_SELFTEST
