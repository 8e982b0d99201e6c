// A frame of corrected stars in structure-of-arrays form: what the frame
// batch (frame_corrector.hpp) writes. Capacity is a template parameter (no
// heap); one array per quantity so that a vector unit can store whole lanes.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/flight/coefficient_table.hpp"

namespace starcal::flight {

template <typename Scalar, std::size_t Capacity>
struct StarFrame {
  static_assert(Capacity > 0u, "a frame holds at least one star");
  using Px = Scalar;
  using Vec = typename TableRepr<Scalar>::Vec;
  static constexpr std::size_t kCapacity = Capacity;

  Px x_px[Capacity]{};  ///< corrected centroid x' = x + Δx (eq. 7 + 8)
  Px y_px[Capacity]{};
  Vec vx[Capacity]{};   ///< unit star vector (eq. 10)
  Vec vy[Capacity]{};
  Vec vz[Capacity]{};
  /// Per-star flags (common::StarStatus values, common/status.hpp), held in 16
  /// bits: a store through an 8-bit (character) type may alias anything,
  /// which keeps compilers from vectorising the loop that writes it.
  std::uint16_t status[Capacity]{};
  std::size_t count = 0;                  ///< stars written by the last correct_frame()
};

}  // namespace starcal::flight
