/// @file
/// HAL analog inputs. The port converts the channels round-robin in its ADC interrupt; reads
/// return the latest completed conversion and never wait.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// The analog inputs the firmware uses.
enum class AdcChannel : uint8_t {
  LightLeft = 0,   ///< left light sensor
  LightRight = 1,  ///< right light sensor
  Ground = 2,      ///< ground reflectance (landmark tape) sensor
};
/// Number of AdcChannel values.
constexpr uint8_t kAdcChannelCount = 3;

/// Latest conversion of @p channel, 10 bit (0..1023, 1023 = AVcc). 0 before the first conversion.
/// A value outside AdcChannel is an HM_ASSERT.
uint16_t adc_get(AdcChannel channel);

}  // namespace hal
}  // namespace hm
