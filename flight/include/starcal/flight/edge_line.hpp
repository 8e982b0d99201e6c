// A mesh edge as a line (the cell walk's and the lookup grid's edge test).
#pragma once

#include <cstdint>

namespace starcal::flight {

/// A mesh edge A -> B as a line: side(p) = a·px + b·py + c = (B - A) x (p - A),
/// positive when p is left of A -> B. Precomputed at load so that an edge test
/// costs two multiply-adds, and so that the two cells sharing an edge
/// evaluate literally the same expression on the same numbers.
template <typename A, typename C>
struct EdgeLine {
  A a;
  A b;
  C c;
};

/// The line of the edge A -> B between Q16 nodes, exactly: a = -(By-Ay),
/// b = Bx-Ax, c = (By-Ay)·Ax - (Bx-Ax)·Ay (the fixed-point runtime's edges,
/// and the exact lookup's).
inline EdgeLine<std::int32_t, std::int64_t> q16_edge_line(std::int32_t ax, std::int32_t ay, std::int32_t bx,
                                                          std::int32_t by) {
  const std::int64_t dx = static_cast<std::int64_t>(bx) - ax;
  const std::int64_t dy = static_cast<std::int64_t>(by) - ay;
  return EdgeLine<std::int32_t, std::int64_t>{static_cast<std::int32_t>(-dy), static_cast<std::int32_t>(dx),
                                              dy * ax - dx * ay};
}

}  // namespace starcal::flight
