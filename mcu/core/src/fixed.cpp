// placeholder, replaced by the fixed-point implementation
#include "hm/core/fixed.hpp"
namespace hm {
int16_t sin_q15(bam16_t angle_bam) { return static_cast<int16_t>(angle_bam); }
}
