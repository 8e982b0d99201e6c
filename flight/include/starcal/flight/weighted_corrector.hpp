// A corrected star with its weight for attitude determination: the star of
// correct_star() (corrector.hpp, bit for bit the same) and the 1σ error of
// its direction per sensor axis, read from the cell the star was corrected
// in (the table's star-weight block, sigma_table.hpp). QUEST / ESOQ / the
// SVD method weight a star by 1/σ²; with one scalar weight per star take
// σ² = (σx² + σy²) / 2 (docs/conventions.md).
//
// No σ: a table without the block, or a star without a cell (non-finite
// centroid, no table, optics of another table) gives sigma_x = sigma_y = 0
// and has_sigma = false; never a NaN. Stars outside the mesh or off the
// detector (their status bits say so) get the σ of the border cell they
// were corrected in.
#pragma once

#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/corrector.hpp"
#include "starcal/flight/frame_optics.hpp"
#include "starcal/flight/sigma_table.hpp"
#include "starcal/flight/star_vector.hpp"

namespace starcal::flight {

/// One corrected star and its σ: arcsec in double / float, Q16 arcsec in
/// fixed point (SigmaRepr).
template <typename Scalar>
struct WeightedStar {
  CorrectedStar<Scalar, typename TableRepr<Scalar>::Vec> star{};
  typename SigmaRepr<Scalar>::Type sigma_x{};  ///< 1σ of ΔLx (0: no σ)
  typename SigmaRepr<Scalar>::Type sigma_y{};  ///< 1σ of ΔLy (0: no σ)
  bool has_sigma = false;                      ///< false: the table has no star-weight block, or the star no cell
};

namespace detail {

/// No cell (correct_star_with leaves the cell unwritten for a non-finite centroid).
inline constexpr std::uint32_t kNoSigmaCell = 0xFFFFFFFFu;

template <typename Scalar, std::size_t NX, std::size_t NY>
inline void attach_sigma(const CoefficientTable<Scalar, NX, NY>& t, std::uint32_t ci, WeightedStar<Scalar>& r) {
  if (ci < static_cast<std::uint32_t>(t.sigma.cells)) {  // cells == 0: no block
    r.sigma_x = t.sigma.xy[2u * ci];
    r.sigma_y = t.sigma.xy[2u * ci + 1u];
    r.has_sigma = true;
  }
}

}  // namespace detail

/// correct_star(t, x, y) and the star's σ (the table's own optics).
template <typename Scalar, std::size_t NX, std::size_t NY>
inline WeightedStar<Scalar> correct_star_weighted(const CoefficientTable<Scalar, NX, NY>& t, Scalar x, Scalar y) {
  WeightedStar<Scalar> r;
  std::uint32_t ci = detail::kNoSigmaCell;
  r.star = detail::correct_star_with(t, t, x, y, &ci);
  r.star.status = static_cast<common::StarStatus>(r.star.status | detail::without_optics_status(t));
  detail::attach_sigma(t, ci, r);
  return r;
}

/// correct_star(t, o, x, y) (the optics of a frame) and the star's σ.
template <typename Scalar, std::size_t NX, std::size_t NY>
inline WeightedStar<Scalar> correct_star_weighted(const CoefficientTable<Scalar, NX, NY>& t,
                                                  const FrameOptics<Scalar>& o, Scalar x, Scalar y) {
  using Vec = typename TableRepr<Scalar>::Vec;
  WeightedStar<Scalar> r;
  if (!detail::optics_match(t, o)) {
    r.star = detail::optics_mismatch_star<Scalar, Vec>(x, y);
    return r;
  }
  std::uint32_t ci = detail::kNoSigmaCell;
  r.star = detail::correct_star_with(t, o, x, y, &ci);
  r.star.status = static_cast<common::StarStatus>(r.star.status | o.status);
  detail::attach_sigma(t, ci, r);
  return r;
}

}  // namespace starcal::flight
