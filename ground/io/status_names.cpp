#include "starcal/ground/io/status_names.hpp"

namespace starcal::ground {

std::string star_status_names(common::StarStatus status) {
  if (status == common::kStarOk) return "ok";
  std::string out;
  common::StarStatus known = 0;
  for (const auto& b : common::kStarStatusBits) {
    known = static_cast<common::StarStatus>(known | b.bit);
    if ((status & b.bit) == 0) continue;
    if (!out.empty()) out += '|';
    out += b.name;
  }
  // A bit this build has no name for still shows, so that nothing is hidden.
  const unsigned rest = static_cast<unsigned>(status) & ~static_cast<unsigned>(known);
  if (rest != 0) {
    if (!out.empty()) out += '|';
    out += "bits_" + std::to_string(rest);
  }
  return out;
}

}  // namespace starcal::ground
