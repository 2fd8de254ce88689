/// @file
/// hm::Status for core code; defined in shared/include/hm/status.hpp (the lowest layer).
#pragma once
#include "hm/status.hpp"
