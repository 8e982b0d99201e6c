// The C interface (starcal/flight/starcal.h) over the C++ runtime: the one
// source file a C firmware build compiles with its C++ compiler (C++17,
// -fno-exceptions -fno-rtti). Everything here is a function: no object with
// a constructor at namespace scope (so no static constructors, no
// .init_array entry), no heap (the stores live in the caller's storage,
// constructed there by placement new), no exceptions, no RTTI.
#include "starcal/flight/starcal.h"

#include <cstddef>
#include <cstdint>
#include <new>  // placement new only: the store is built in storage the caller owns, never on a heap
#include <type_traits>

#include "starcal/common/status.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/flight/weighted_corrector.hpp"

namespace {

namespace fl = starcal::flight;
namespace sc = starcal::common;

constexpr std::size_t kCap = STARCAL_C_CAPACITY;
template <typename Scalar>
using Store = fl::TableStore<Scalar, kCap, kCap>;

// The caller's storage must hold the C++ store exactly: a mismatch means the
// macros of starcal.h no longer describe the runtime (after a change of
// CoefficientTable); reprint the sizes with sizeof(TableStore<S, N, N>).
static_assert(sizeof(Store<double>) == STARCAL_STORE_BYTES_F64, "STARCAL_STORE_BYTES_F64 != sizeof(TableStore<double>)");
static_assert(sizeof(Store<float>) == STARCAL_STORE_BYTES_F32, "STARCAL_STORE_BYTES_F32 != sizeof(TableStore<float>)");
static_assert(sizeof(Store<fl::FixedPx>) == STARCAL_STORE_BYTES_FIXED,
              "STARCAL_STORE_BYTES_FIXED != sizeof(TableStore<FixedPx>)");
static_assert(sizeof(starcal_store_f64) == sizeof(Store<double>) && sizeof(starcal_store_f32) == sizeof(Store<float>) &&
                  sizeof(starcal_store_fixed) == sizeof(Store<fl::FixedPx>),
              "the C storage unions add no padding");
static_assert(alignof(starcal_store_f64) >= alignof(Store<double>) &&
                  alignof(starcal_store_f32) >= alignof(Store<float>) &&
                  alignof(starcal_store_fixed) >= alignof(Store<fl::FixedPx>),
              "the C storage is aligned for the store");
static_assert(sizeof(starcal_optics_f64) == sizeof(fl::FrameOptics<double>) &&
                  sizeof(starcal_optics_f32) == sizeof(fl::FrameOptics<float>) &&
                  sizeof(starcal_optics_fixed) == sizeof(fl::FrameOptics<fl::FixedPx>),
              "STARCAL_OPTICS_BYTES_* != sizeof(FrameOptics<S>)");
static_assert(alignof(starcal_optics_f64) >= alignof(fl::FrameOptics<double>) &&
                  alignof(starcal_optics_f32) >= alignof(fl::FrameOptics<float>) &&
                  alignof(starcal_optics_fixed) >= alignof(fl::FrameOptics<fl::FixedPx>),
              "the C optics storage is aligned for the optics");
static_assert(STARCAL_MAX_BATCH_STARS == fl::kMaxBatchStars, "batch limit");
static_assert(STARCAL_Q16_ONE == (1 << fl::FixedPx::kFracBits) && STARCAL_Q30_ONE == (1 << fl::FixedUnit::kFracBits),
              "fixed-point formats");

// The C enumerators are the C++ values, bit for bit: one assertion per value,
// and one on each count, so that a status added on the C++ side without its
// C name fails to compile here.
constexpr bool same(starcal_table_status c, sc::TableStatus s) {
  return static_cast<int>(c) == static_cast<int>(s);
}
static_assert(same(STARCAL_TABLE_OK, sc::TableStatus::kOk), "ok");
static_assert(same(STARCAL_TABLE_TOO_SHORT, sc::TableStatus::kTooShort), "too_short");
static_assert(same(STARCAL_TABLE_BAD_MAGIC, sc::TableStatus::kBadMagic), "bad_magic");
static_assert(same(STARCAL_TABLE_BAD_VERSION, sc::TableStatus::kBadVersion), "bad_version");
static_assert(same(STARCAL_TABLE_BAD_SCALAR_KIND, sc::TableStatus::kBadScalarKind), "bad_scalar_kind");
static_assert(same(STARCAL_TABLE_SIZE_MISMATCH, sc::TableStatus::kSizeMismatch), "size_mismatch");
static_assert(same(STARCAL_TABLE_BAD_CRC, sc::TableStatus::kBadCrc), "bad_crc");
static_assert(same(STARCAL_TABLE_DIMENSION_OUT_OF_RANGE, sc::TableStatus::kDimensionOutOfRange), "dimension_out_of_range");
static_assert(same(STARCAL_TABLE_EXCEEDS_CAPACITY, sc::TableStatus::kExceedsCapacity), "exceeds_capacity");
static_assert(same(STARCAL_TABLE_NON_FINITE, sc::TableStatus::kNonFinite), "non_finite");
static_assert(same(STARCAL_TABLE_OUT_OF_RANGE, sc::TableStatus::kOutOfRange), "out_of_range");
static_assert(same(STARCAL_TABLE_BAD_MESH, sc::TableStatus::kBadMesh), "bad_mesh");
static_assert(same(STARCAL_TABLE_LOOKUP_UNBOUNDED, sc::TableStatus::kLookupUnbounded), "lookup_unbounded");
static_assert(same(STARCAL_TABLE_RESERVED_NONZERO, sc::TableStatus::kReservedNonZero), "reserved_nonzero");
static_assert(same(STARCAL_TABLE_NO_ACTIVE_TABLE, sc::TableStatus::kNoActiveTable), "no_active_table");
static_assert(same(STARCAL_TABLE_SLOT_BUSY, sc::TableStatus::kSlotBusy), "slot_busy");
static_assert(same(STARCAL_TABLE_NOTHING_TO_ACTIVATE, sc::TableStatus::kNothingToActivate), "nothing_to_activate");
static_assert(same(STARCAL_TABLE_BAD_BLOCK, sc::TableStatus::kBadBlock), "bad_block");
static_assert(same(STARCAL_TABLE_UNKNOWN_BLOCK, sc::TableStatus::kUnknownBlock), "unknown_block");
static_assert(same(STARCAL_TABLE_BAD_ALIGNMENT, sc::TableStatus::kBadAlignment), "bad_alignment");
static_assert(STARCAL_TABLE_STATUS_COUNT == sc::kTableStatusCount,
              "a TableStatus without a starcal_table_status: add it to starcal.h and assert it above");
static_assert(STARCAL_STAR_OK == sc::kStarOk, "star ok");
static_assert(STARCAL_STAR_EXTRAPOLATED == sc::kStarExtrapolated, "extrapolated");
static_assert(STARCAL_STAR_FLAGGED_CELL == sc::kStarFlaggedCell, "flagged_cell");
static_assert(STARCAL_STAR_OFF_DETECTOR == sc::kStarOffDetector, "off_detector");
static_assert(STARCAL_STAR_NON_FINITE == sc::kStarNonFinite, "non_finite");
static_assert(STARCAL_STAR_NO_TABLE == sc::kStarNoTable, "no_table");
static_assert(STARCAL_STAR_NUMERICAL_FAULT == sc::kStarNumericalFault, "numerical_fault");
static_assert(STARCAL_STAR_TEMPERATURE_OUTSIDE_CALIBRATION == sc::kStarTemperatureOutsideCalibration,
              "temperature_outside_calibration");
static_assert(STARCAL_STAR_REFERENCE_TEMPERATURE == sc::kStarReferenceTemperature, "reference_temperature");
static_assert(STARCAL_STAR_FLAG_COUNT == sc::kStarStatusBitCount,
              "a StarStatus bit without a starcal_star_flag: add it to starcal.h and assert it above");

// The table info is the C++ TableIdentity, field for field.
static_assert(sizeof(starcal_table_info) == sizeof(fl::TableIdentity), "starcal_table_info == TableIdentity");
static_assert(offsetof(starcal_table_info, exact_lookup) == offsetof(fl::TableIdentity, exact_lookup), "same layout");
static_assert(offsetof(starcal_table_info, scurve_phase_slope_q8) == offsetof(fl::TableIdentity, scurve_phase_slope_q8),
              "same layout");

/// Per runtime scalar: the C storage and result types, and the conversions
/// between the C values and the runtime's.
template <typename Scalar>
struct CKind;
template <typename T, typename CStoreT, typename CStarT, typename COpticsT>
struct FloatKind {
  using CStore = CStoreT;
  using COptics = COpticsT;
  using CStar = CStarT;
  using In = T;
  static T in(In v) { return v; }
  static void echo(In x, In y, CStar& o) {
    o.x_px = x;
    o.y_px = y;
  }
  static void out(const fl::CorrectedStar<T, T>& c, CStar& o) {
    o.x_px = c.x_px;
    o.y_px = c.y_px;
    o.vx = c.v.x;
    o.vy = c.v.y;
    o.vz = c.v.z;
    o.status = c.status;
  }
};
template <>
struct CKind<double> : FloatKind<double, starcal_store_f64, starcal_star_f64, starcal_optics_f64> {};
template <>
struct CKind<float> : FloatKind<float, starcal_store_f32, starcal_star_f32, starcal_optics_f32> {};
template <>
struct CKind<fl::FixedPx> {
  using CStore = starcal_store_fixed;
  using CStar = starcal_star_fixed;
  using COptics = starcal_optics_fixed;
  using In = std::int32_t;
  static fl::FixedPx in(In v) { return fl::FixedPx::from_raw(v); }
  static void echo(In x, In y, CStar& o) {
    o.x_q16 = x;
    o.y_q16 = y;
  }
  static void out(const fl::CorrectedStar<fl::FixedPx, fl::FixedUnit>& c, CStar& o) {
    o.x_q16 = c.x_px.raw();
    o.y_q16 = c.y_px.raw();
    o.vx_q30 = c.v.x.raw();
    o.vy_q30 = c.v.y.raw();
    o.vz_q30 = c.v.z.raw();
    o.status = c.status;
  }
};

/// Per runtime scalar: the C type of a star's σ, and its conversion.
template <typename Scalar>
struct CSigma;
template <>
struct CSigma<double> {
  using Type = starcal_sigma_f64;
  static void out(const fl::WeightedStar<double>& w, Type& o) {
    o.x_arcsec = w.sigma_x;
    o.y_arcsec = w.sigma_y;
    o.has_sigma = w.has_sigma ? 1u : 0u;
  }
};
template <>
struct CSigma<float> {
  using Type = starcal_sigma_f32;
  static void out(const fl::WeightedStar<float>& w, Type& o) {
    o.x_arcsec = w.sigma_x;
    o.y_arcsec = w.sigma_y;
    o.has_sigma = w.has_sigma ? 1u : 0u;
  }
};
template <>
struct CSigma<fl::FixedPx> {
  using Type = starcal_sigma_fixed;
  static void out(const fl::WeightedStar<fl::FixedPx>& w, Type& o) {
    o.x_q16 = w.sigma_x;
    o.y_q16 = w.sigma_y;
    o.has_sigma = w.has_sigma ? 1u : 0u;
  }
};

// The store constructed in the caller's bytes by init().
template <typename S>
Store<S>* store_in(typename CKind<S>::CStore* s) {
  return s == nullptr ? nullptr : std::launder(reinterpret_cast<Store<S>*>(s->bytes));
}
template <typename S>
const Store<S>* store_in(const typename CKind<S>::CStore* s) {
  return s == nullptr ? nullptr : std::launder(reinterpret_cast<const Store<S>*>(s->bytes));
}

starcal_table_status to_c(sc::TableStatus s) { return static_cast<starcal_table_status>(s); }

/// Whether p is aligned as a T (checked before anything is read through p).
template <typename T>
bool aligned_for(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p) % alignof(T) == 0u;
}

template <typename S>
starcal_table_status init(typename CKind<S>::CStore* s, std::size_t bytes) {
  if (s == nullptr) return STARCAL_TABLE_NO_ACTIVE_TABLE;
  if (!aligned_for<typename CKind<S>::CStore>(s)) return STARCAL_TABLE_BAD_ALIGNMENT;
  if (bytes != sizeof(Store<S>)) return STARCAL_TABLE_SIZE_MISMATCH;
  // Placement new into the caller's storage (no allocation; c_api.symbols checks the library has no heap symbols).
  ::new (static_cast<void*>(s->bytes)) Store<S>();
  return STARCAL_TABLE_OK;
}

template <typename S>
starcal_table_status load(typename CKind<S>::CStore* s, const std::uint8_t* bytes, std::size_t len) {
  Store<S>* st = store_in<S>(s);
  return st == nullptr ? STARCAL_TABLE_NO_ACTIVE_TABLE : to_c(st->load(bytes, len));
}

template <typename S>
starcal_table_status activate(typename CKind<S>::CStore* s) {
  Store<S>* st = store_in<S>(s);
  return st == nullptr ? STARCAL_TABLE_NO_ACTIVE_TABLE : to_c(st->activate());
}

template <typename S>
starcal_table_status load_and_activate(typename CKind<S>::CStore* s, const std::uint8_t* bytes, std::size_t len) {
  Store<S>* st = store_in<S>(s);
  return st == nullptr ? STARCAL_TABLE_NO_ACTIVE_TABLE : to_c(st->load_and_activate(bytes, len));
}

template <typename S>
starcal_table_status table_info(const typename CKind<S>::CStore* s, starcal_table_info* out) {
  const Store<S>* st = store_in<S>(s);
  if (st == nullptr || out == nullptr) return STARCAL_TABLE_NO_ACTIVE_TABLE;
  fl::TableIdentity id;
  const sc::TableStatus r = st->identity(id);
  if (r != sc::TableStatus::kOk) return to_c(r);
  starcal_table_info c{};
  c.crc32 = id.crc32;
  c.activations = id.activations;
  c.total_bytes = id.total_bytes;
  c.thermal_lo_q16 = id.thermal_lo_q16;
  c.thermal_hi_q16 = id.thermal_hi_q16;
  c.thermal_reference_q16 = id.thermal_reference_q16;
  c.format_version = id.format_version;
  c.nx = id.nx;
  c.ny = id.ny;
  c.detector_width = id.detector_width;
  c.detector_height = id.detector_height;
  c.scurve_bins = id.scurve_bins;
  c.scurve_phase_slope_q8 = id.scurve_phase_slope_q8;
  c.scalar_kind = id.scalar_kind;
  c.slot = id.slot;
  c.thermal_order = id.thermal_order;
  c.exact_lookup = id.exact_lookup;
  *out = c;
  return STARCAL_TABLE_OK;
}

template <typename S>
starcal_table_status verify(const typename CKind<S>::CStore* s) {
  const Store<S>* st = store_in<S>(s);
  return st == nullptr ? STARCAL_TABLE_NO_ACTIVE_TABLE : to_c(st->verify());
}

/// One star against a pinned table (nullptr: no table).
template <typename S>
typename CKind<S>::CStar correct_one(const fl::CoefficientTable<S, kCap, kCap>* t, typename CKind<S>::In x,
                                     typename CKind<S>::In y) {
  typename CKind<S>::CStar r{};
  if (t == nullptr) {
    CKind<S>::echo(x, y, r);
    r.status = STARCAL_STAR_NO_TABLE;
  } else {
    CKind<S>::out(fl::correct_star(*t, CKind<S>::in(x), CKind<S>::in(y)), r);
  }
  return r;
}

template <typename S>
std::uint8_t correct(const typename CKind<S>::CStore* s, typename CKind<S>::In x, typename CKind<S>::In y,
                     typename CKind<S>::CStar* out) {
  const Store<S>* st = store_in<S>(s);
  const auto reader = st == nullptr ? typename Store<S>::Reader{} : st->acquire();
  const typename CKind<S>::CStar r = correct_one<S>(reader.table(), x, y);
  if (out != nullptr) *out = r;
  return r.status;
}

/// One star and its σ (flight/weighted_corrector.hpp) against the pinned
/// active table; no table: the zero vector, STARCAL_STAR_NO_TABLE, no σ.
template <typename S>
std::uint8_t correct_weighted(const typename CKind<S>::CStore* s, typename CKind<S>::In x, typename CKind<S>::In y,
                              typename CKind<S>::CStar* out, typename CSigma<S>::Type* sigma) {
  const Store<S>* st = store_in<S>(s);
  const auto reader = st == nullptr ? typename Store<S>::Reader{} : st->acquire();
  typename CKind<S>::CStar r{};
  typename CSigma<S>::Type g{};
  if (reader.table() == nullptr) {
    CKind<S>::echo(x, y, r);
    r.status = STARCAL_STAR_NO_TABLE;
  } else {
    const fl::WeightedStar<S> w = fl::correct_star_weighted(*reader.table(), CKind<S>::in(x), CKind<S>::in(y));
    CKind<S>::out(w.star, r);
    CSigma<S>::out(w, g);
  }
  if (out != nullptr) *out = r;
  if (sigma != nullptr) *sigma = g;
  return r.status;
}

template <typename S>
std::size_t correct_many(const typename CKind<S>::CStore* s, const typename CKind<S>::In* x,
                         const typename CKind<S>::In* y, std::size_t count, typename CKind<S>::CStar* out) {
  const Store<S>* st = store_in<S>(s);
  if (st == nullptr || x == nullptr || y == nullptr || out == nullptr) return 0u;  // starcal.h: writes nothing
  const std::size_t n = count < fl::kMaxBatchStars ? count : fl::kMaxBatchStars;
  const auto reader = st->acquire();  // one pin for the batch
  for (std::size_t k = 0; k < n; ++k) out[k] = correct_one<S>(reader.table(), x[k], y[k]);
  return n;
}

// The optics live in the caller's bytes: optics_at() builds them there (placement
// new, a copy of the optics made on the stack), the corrections read them.
template <typename S>
using Optics = fl::FrameOptics<S>;
static_assert(std::is_trivially_copyable<Optics<double>>::value && std::is_trivially_copyable<Optics<float>>::value &&
                  std::is_trivially_copyable<Optics<fl::FixedPx>>::value,
              "optics are plain bytes");

template <typename S>
starcal_table_status optics_at(const typename CKind<S>::CStore* s, typename CKind<S>::In t, typename CKind<S>::COptics* f) {
  const Store<S>* st = store_in<S>(s);
  if (st == nullptr || f == nullptr) return STARCAL_TABLE_NO_ACTIVE_TABLE;
  if (!aligned_for<typename CKind<S>::COptics>(f)) return STARCAL_TABLE_BAD_ALIGNMENT;
  const auto reader = st->acquire();
  if (reader.table() == nullptr) return STARCAL_TABLE_NO_ACTIVE_TABLE;
  Optics<S> made;
  const sc::TableStatus r = fl::optics_at(*reader.table(), CKind<S>::in(t), made);
  if (r != sc::TableStatus::kOk) return to_c(r);  // the caller's optics unchanged
  ::new (static_cast<void*>(f->bytes)) Optics<S>(made);
  return STARCAL_TABLE_OK;
}

/// One star against a pinned table with optics (nullptr: no table or no optics).
template <typename S>
typename CKind<S>::CStar correct_one_in(const fl::CoefficientTable<S, kCap, kCap>* t, const Optics<S>* o,
                                        typename CKind<S>::In x, typename CKind<S>::In y) {
  typename CKind<S>::CStar r{};
  if (t == nullptr || o == nullptr) {
    CKind<S>::echo(x, y, r);
    r.status = STARCAL_STAR_NO_TABLE;
  } else {
    CKind<S>::out(fl::correct_star(*t, *o, CKind<S>::in(x), CKind<S>::in(y)), r);
  }
  return r;
}

template <typename S>
const Optics<S>* optics_in(const typename CKind<S>::COptics* f) {
  return f == nullptr ? nullptr : std::launder(reinterpret_cast<const Optics<S>*>(f->bytes));
}

template <typename S>
std::uint8_t correct_in_frame(const typename CKind<S>::CStore* s, const typename CKind<S>::COptics* f,
                              typename CKind<S>::In x, typename CKind<S>::In y, typename CKind<S>::CStar* out) {
  const Store<S>* st = store_in<S>(s);
  const auto reader = st == nullptr ? typename Store<S>::Reader{} : st->acquire();
  const typename CKind<S>::CStar r = correct_one_in<S>(reader.table(), optics_in<S>(f), x, y);
  if (out != nullptr) *out = r;
  return r.status;
}

template <typename S>
std::size_t correct_many_in_frame(const typename CKind<S>::CStore* s, const typename CKind<S>::COptics* f,
                                  const typename CKind<S>::In* x, const typename CKind<S>::In* y, std::size_t count,
                                  typename CKind<S>::CStar* out) {
  const Store<S>* st = store_in<S>(s);
  if (st == nullptr || x == nullptr || y == nullptr || out == nullptr) return 0u;  // starcal.h: writes nothing
  const std::size_t n = count < fl::kMaxBatchStars ? count : fl::kMaxBatchStars;
  const auto reader = st->acquire();  // one pin for the batch
  const Optics<S>* o = optics_in<S>(f);
  for (std::size_t k = 0; k < n; ++k) out[k] = correct_one_in<S>(reader.table(), o, x[k], y[k]);
  return n;
}

}  // namespace

extern "C" {

const char* starcal_table_status_name(starcal_table_status status) {
  const int v = static_cast<int>(status);
  if (v < 0 || v >= STARCAL_TABLE_STATUS_COUNT) return "unknown";
  return sc::table_status_name(static_cast<sc::TableStatus>(v));
}

const char* starcal_star_flag_name(starcal_star_flag flag) {
  const int v = static_cast<int>(flag);
  if (v == STARCAL_STAR_OK) return "ok";
  for (const sc::StarStatusBit& b : sc::kStarStatusBits) {
    if (v == static_cast<int>(b.bit)) return b.name;
  }
  return "unknown";
}

// The three scalar families, spelled out (a macro would hide them from
// debuggers and grep).
starcal_table_status starcal_f64_init(starcal_store_f64* s, size_t n) { return init<double>(s, n); }
starcal_table_status starcal_f64_load(starcal_store_f64* s, const uint8_t* b, size_t n) { return load<double>(s, b, n); }
starcal_table_status starcal_f64_activate(starcal_store_f64* s) { return activate<double>(s); }
starcal_table_status starcal_f64_verify(const starcal_store_f64* s) { return verify<double>(s); }
starcal_table_status starcal_f64_load_and_activate(starcal_store_f64* s, const uint8_t* b, size_t n) {
  return load_and_activate<double>(s, b, n);
}
starcal_table_status starcal_f64_table_info(const starcal_store_f64* s, starcal_table_info* info) {
  return table_info<double>(s, info);
}
uint8_t starcal_f64_correct(const starcal_store_f64* s, double x, double y, starcal_star_f64* out) {
  return correct<double>(s, x, y, out);
}
uint8_t starcal_f64_correct_weighted(const starcal_store_f64* s, double x, double y, starcal_star_f64* out,
                                   starcal_sigma_f64* sigma) {
  return correct_weighted<double>(s, x, y, out, sigma);
}
size_t starcal_f64_correct_many(const starcal_store_f64* s, const double* x, const double* y, size_t n,
                                starcal_star_f64* out) {
  return correct_many<double>(s, x, y, n, out);
}
starcal_table_status starcal_f64_optics_at(const starcal_store_f64* s, double t, starcal_optics_f64* f) {
  return optics_at<double>(s, t, f);
}
uint8_t starcal_f64_correct_in_frame(const starcal_store_f64* s, const starcal_optics_f64* f, double x, double y,
                                  starcal_star_f64* out) {
  return correct_in_frame<double>(s, f, x, y, out);
}
size_t starcal_f64_correct_many_in_frame(const starcal_store_f64* s, const starcal_optics_f64* f, const double* x,
                                       const double* y, size_t n, starcal_star_f64* out) {
  return correct_many_in_frame<double>(s, f, x, y, n, out);
}

starcal_table_status starcal_f32_init(starcal_store_f32* s, size_t n) { return init<float>(s, n); }
starcal_table_status starcal_f32_load(starcal_store_f32* s, const uint8_t* b, size_t n) { return load<float>(s, b, n); }
starcal_table_status starcal_f32_activate(starcal_store_f32* s) { return activate<float>(s); }
starcal_table_status starcal_f32_verify(const starcal_store_f32* s) { return verify<float>(s); }
starcal_table_status starcal_f32_load_and_activate(starcal_store_f32* s, const uint8_t* b, size_t n) {
  return load_and_activate<float>(s, b, n);
}
starcal_table_status starcal_f32_table_info(const starcal_store_f32* s, starcal_table_info* info) {
  return table_info<float>(s, info);
}
uint8_t starcal_f32_correct(const starcal_store_f32* s, float x, float y, starcal_star_f32* out) {
  return correct<float>(s, x, y, out);
}
uint8_t starcal_f32_correct_weighted(const starcal_store_f32* s, float x, float y, starcal_star_f32* out,
                                   starcal_sigma_f32* sigma) {
  return correct_weighted<float>(s, x, y, out, sigma);
}
size_t starcal_f32_correct_many(const starcal_store_f32* s, const float* x, const float* y, size_t n,
                                starcal_star_f32* out) {
  return correct_many<float>(s, x, y, n, out);
}
starcal_table_status starcal_f32_optics_at(const starcal_store_f32* s, float t, starcal_optics_f32* f) {
  return optics_at<float>(s, t, f);
}
uint8_t starcal_f32_correct_in_frame(const starcal_store_f32* s, const starcal_optics_f32* f, float x, float y,
                                  starcal_star_f32* out) {
  return correct_in_frame<float>(s, f, x, y, out);
}
size_t starcal_f32_correct_many_in_frame(const starcal_store_f32* s, const starcal_optics_f32* f, const float* x,
                                       const float* y, size_t n, starcal_star_f32* out) {
  return correct_many_in_frame<float>(s, f, x, y, n, out);
}

starcal_table_status starcal_fixed_init(starcal_store_fixed* s, size_t n) { return init<fl::FixedPx>(s, n); }
starcal_table_status starcal_fixed_load(starcal_store_fixed* s, const uint8_t* b, size_t n) {
  return load<fl::FixedPx>(s, b, n);
}
starcal_table_status starcal_fixed_activate(starcal_store_fixed* s) { return activate<fl::FixedPx>(s); }
starcal_table_status starcal_fixed_verify(const starcal_store_fixed* s) { return verify<fl::FixedPx>(s); }
starcal_table_status starcal_fixed_load_and_activate(starcal_store_fixed* s, const uint8_t* b, size_t n) {
  return load_and_activate<fl::FixedPx>(s, b, n);
}
starcal_table_status starcal_fixed_table_info(const starcal_store_fixed* s, starcal_table_info* info) {
  return table_info<fl::FixedPx>(s, info);
}
uint8_t starcal_fixed_correct(const starcal_store_fixed* s, int32_t x, int32_t y, starcal_star_fixed* out) {
  return correct<fl::FixedPx>(s, x, y, out);
}
uint8_t starcal_fixed_correct_weighted(const starcal_store_fixed* s, int32_t x, int32_t y, starcal_star_fixed* out,
                                   starcal_sigma_fixed* sigma) {
  return correct_weighted<fl::FixedPx>(s, x, y, out, sigma);
}
size_t starcal_fixed_correct_many(const starcal_store_fixed* s, const int32_t* x, const int32_t* y, size_t n,
                                  starcal_star_fixed* out) {
  return correct_many<fl::FixedPx>(s, x, y, n, out);
}
starcal_table_status starcal_fixed_optics_at(const starcal_store_fixed* s, int32_t t, starcal_optics_fixed* f) {
  return optics_at<fl::FixedPx>(s, t, f);
}
uint8_t starcal_fixed_correct_in_frame(const starcal_store_fixed* s, const starcal_optics_fixed* f, int32_t x, int32_t y,
                                  starcal_star_fixed* out) {
  return correct_in_frame<fl::FixedPx>(s, f, x, y, out);
}
size_t starcal_fixed_correct_many_in_frame(const starcal_store_fixed* s, const starcal_optics_fixed* f, const int32_t* x,
                                       const int32_t* y, size_t n, starcal_star_fixed* out) {
  return correct_many_in_frame<fl::FixedPx>(s, f, x, y, n, out);
}

}  // extern "C"
