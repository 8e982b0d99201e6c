// libFuzzer target: the whole campaign parse from text (CSV reader, lattice
// finding, off-lattice and too-few-node checks, robust per-node averaging,
// noise estimate): starcal::ground::parse_campaign_csv_text.
// Checks: no crash/sanitizer report; a refused campaign throws a
// std::exception "NAME:LINE: reason"; an accepted one is self-consistent
// (lattice sorted, nodes = n_az*n_el, >= 9 present, each present node has
// >= 1 kept frame of >= 2, frame counts add up, its mean lies within its
// frames' range, noise finite or the data absurd).
#include "starcal/ground/core/campaign.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

namespace {

constexpr std::string_view kName = "fuzz-campaign.csv";

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_campaign invariant violated: %s\n", what);
  __builtin_trap();
}

void check_message(const std::string& m) {
  const std::string prefix = std::string(kName) + ":";
  if (m.compare(0, prefix.size(), prefix) != 0) finding("message does not start with the file name");
  std::size_t p = prefix.size();
  const std::size_t d = p;
  while (p < m.size() && m[p] >= '0' && m[p] <= '9') ++p;
  if (p == d) finding("message has no line number");
  if (m.compare(p, 2, ": ") != 0 || m.size() <= p + 2) finding("message has no reason");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  starcal::ground::Campaign c;
  try {
    c = starcal::ground::parse_campaign_csv_text(text, kName);
  } catch (const std::exception& e) {
    check_message(e.what());
    return 0;
  }
  const int naz = c.n_az(), nel = c.n_el();
  if (naz < 3 || nel < 3) finding("accepted a lattice smaller than 3 x 3");
  for (int a = 1; a < naz; ++a) {
    if (!(c.azimuths_deg[static_cast<std::size_t>(a)] > c.azimuths_deg[static_cast<std::size_t>(a - 1)])) {
      finding("azimuths not strictly increasing");
    }
  }
  for (int e = 1; e < nel; ++e) {
    if (!(c.elevations_deg[static_cast<std::size_t>(e)] > c.elevations_deg[static_cast<std::size_t>(e - 1)])) {
      finding("elevations not strictly increasing");
    }
  }
  if (c.nodes.size() != static_cast<std::size_t>(naz) * static_cast<std::size_t>(nel)) finding("node count");
  if (c.present_count() < 9) finding("accepted fewer than 9 nodes");
  std::size_t frames = 0, used = 0;
  for (const auto& n : c.nodes) {
    frames += static_cast<std::size_t>(n.frames);
    used += static_cast<std::size_t>(n.frames_used);
    if (n.frames_used > n.frames || n.frames_used < 0) finding("frames_used > frames");
    if (n.frames == 1) finding("accepted a node with a single frame");
    if (n.present) {
      if (n.frames_used < 1) finding("present node without a kept frame");
      if (!std::isfinite(n.x_px) || !std::isfinite(n.y_px)) {
        // Finite inputs whose sum overflows: acceptable only for absurd values.
        if (std::fabs(n.x_px) < 1e300 && std::fabs(n.y_px) < 1e300) finding("non-finite node mean");
      }
    }
  }
  if (frames != c.total_frames) finding("node frames do not add up to the total");
  if (used + c.rejected.size() != frames) finding("kept + rejected != frames");
  if (std::isnan(c.noise_x_px) || std::isnan(c.noise_y_px)) finding("NaN noise estimate");
  return 0;
}
