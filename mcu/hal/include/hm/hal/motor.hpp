/// @file
/// HAL drive motors (PWM + direction per side) and the sweep servo.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// Full-scale motor duty: |duty| == kMotorDutyMax is 100 % PWM.
constexpr int16_t kMotorDutyMax = 255;

/// Sets both drive motors. Duties are signed, positive drives the wheel forward, range
/// [-kMotorDutyMax, kMotorDutyMax]; values outside are clamped. Takes effect at the next PWM
/// period.
void motor_set(int16_t left_duty, int16_t right_duty);

/// Points the sonar sweep servo. @p angle_bam is signed binary angle from straight ahead
/// (16384 = 90 deg, counter-clockwise positive), clamped to [-16384, 16384]; the port maps
/// -90..+90 deg to a 1000..2000 us pulse. Boards without a servo ignore it.
void servo_set(int16_t angle_bam);

}  // namespace hal
}  // namespace hm
