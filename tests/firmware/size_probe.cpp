// Size/stack probe (toolchains/size-table.sh): the runtime's entry points
// as extern "C" functions, compiled alone with -Os -fstack-usage
// -fcallgraph-info=su, so that their code and frames can be measured per
// target. Entry names: starcal_probe_<what>_<scalar>; the scalars built are
// chosen by STARCAL_PROBE_F64 / _F32 / _FIXED.
#include <cstddef>
#include <cstdint>

#include "starcal/flight/runtime.hpp"

namespace fl = starcal::flight;
using starcal::common::TableStatus;

#define STARCAL_PROBE(S, T)                                                                                   \
  using Store_##S = fl::TableStore<T, 16, 16>;                                                               \
  using Out_##S = fl::CorrectedStar<T, fl::TableRepr<T>::Vec>;                                               \
  extern "C" int starcal_probe_load_##S(Store_##S* st, const std::uint8_t* b, std::size_t n) {               \
    return static_cast<int>(st->load_and_activate(b, n));                                                    \
  }                                                                                                           \
  extern "C" int starcal_probe_verify_##S(const Store_##S* st) { return static_cast<int>(st->verify()); }   \
  extern "C" void starcal_probe_correct_##S(const Store_##S::Table* t, T x, T y, Out_##S* out) {             \
    *out = fl::correct_star(*t, x, y);                                                                        \
  }                                                                                                           \
  extern "C" std::size_t starcal_probe_batch_##S(const Store_##S::Table* t, const T* x, const T* y,          \
                                                 std::size_t n, Out_##S* out) {                              \
    return fl::correct_batch(*t, x, y, n, out);                                                               \
  }                                                                                                           \
  extern "C" std::size_t starcal_probe_frame_##S(const Store_##S::Table* t, const T* x, const T* y,          \
                                                 std::size_t n, fl::StarFrame<T, 64>* out) {                 \
    return fl::correct_frame(*t, x, y, n, *out);                                                              \
  }

#if STARCAL_PROBE_F64
STARCAL_PROBE(f64, double)
#endif
#if STARCAL_PROBE_F32
STARCAL_PROBE(f32, float)
#endif
#if STARCAL_PROBE_FIXED
STARCAL_PROBE(fixed, fl::FixedPx)
#endif
