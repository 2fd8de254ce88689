/// @file
/// hm::Status for the protocol code. The enum lives in mcu/core (status.hpp there lists the values
/// and says they are stable on the wire); hm_proto does not have mcu/core/include on its include
/// path, so it is reached relative to this file (both folders are in the same source tree).
#pragma once
#include "../../../../mcu/core/include/hm/core/status.hpp"
