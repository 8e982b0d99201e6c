// The readable form of a per-star status (apply's status_names column):
// the names of the set bits from common's kStarStatusBits, joined by '|',
// "ok" for 0.
#pragma once

#include <string>

#include "starcal/common/status.hpp"

namespace starcal::ground {

std::string star_status_names(common::StarStatus status);

}  // namespace starcal::ground
