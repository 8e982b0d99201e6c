/* starcal flight runtime: the C interface (C99; C++ may include it too).
 *
 * For flight software written in C: the same double-buffered table store and
 * the same correction as the C++ runtime (starcal/flight/runtime.hpp), behind
 * plain functions. The implementation is ONE C++17 source file,
 * flight/src/starcal_c.cpp, that the firmware build compiles with its C++
 * compiler (CMake: link starcal::flight_c). It uses no heap, no exceptions,
 * no RTTI and has no static constructors; the caller owns every byte of
 * state.
 *
 * Storage. A store (two decoded table slots plus the switch) lives in memory
 * the caller provides, one type per runtime scalar:
 *     static starcal_store_f32 store;              -- in .bss
 *     starcal_f32_init(&store, sizeof store);       -- once, before any other call
 * Its size is the compile-time constant STARCAL_STORE_BYTES_<SCALAR> of the
 * capacity STARCAL_C_CAPACITY (nodes per axis; 10, 16 or 32, default 16),
 * which must be the same for the C code and for starcal_c.cpp (the CMake
 * target passes it to both; init refuses a store of another size).
 *
 * Table management (cFE Table Services style, one writer task):
 *     load      decodes and validates into the INACTIVE slot (the active table
 *               stays in use and untouched, whatever the bytes are)
 *     activate  makes the loaded table the active one (one atomic store)
 *     verify    the scrub: re-checks the checksum of the active decoded table
 * Correction (any task or interrupt): correct (one star) and correct_many
 * (a batch, up to STARCAL_MAX_BATCH_STARS per call) pin the active table for
 * the duration of the call, so a load in another task never overwrites it.
 *
 * Scalars: _f64 (double), _f32 (float), _fixed (32-bit fixed point: pixel
 * positions in Q16, star vector components in Q30; no floating point at all).
 *
 * Every status value equals the C++ runtime's (common/status.hpp) bit for bit,
 * and every C++ status has its C name here: starcal_c.cpp checks both at
 * compile time (each value, and the counts).
 */
#ifndef STARCAL_FLIGHT_STARCAL_H
#define STARCAL_FLIGHT_STARCAL_H

#include <stddef.h>
#include <stdint.h>

#include "starcal_version.h" /* STARCAL_VERSION_MAJOR / _MINOR / _PATCH / _STRING */

#ifdef __cplusplus
extern "C" {
#endif

/* ---- capacity ------------------------------------------------------------ */

#ifndef STARCAL_C_CAPACITY
#define STARCAL_C_CAPACITY 16
#endif

/* Bytes of one store (sizeof the C++ TableStore<Scalar, N, N>), per capacity;
 * the same on every supported target (x86-64, AArch64, PowerPC, Cortex-M). */
#define STARCAL_STORE_BYTES_F64_10x10 97128u
#define STARCAL_STORE_BYTES_F32_10x10 75880u
#define STARCAL_STORE_BYTES_FIXED_10x10 73960u
#define STARCAL_STORE_BYTES_F64_16x16 233448u
#define STARCAL_STORE_BYTES_F32_16x16 185800u
#define STARCAL_STORE_BYTES_FIXED_16x16 183784u
#define STARCAL_STORE_BYTES_F64_32x32 512168u
#define STARCAL_STORE_BYTES_F32_32x32 332168u
#define STARCAL_STORE_BYTES_FIXED_32x32 329896u

#if STARCAL_C_CAPACITY == 10
#define STARCAL_STORE_BYTES_F64 STARCAL_STORE_BYTES_F64_10x10
#define STARCAL_STORE_BYTES_F32 STARCAL_STORE_BYTES_F32_10x10
#define STARCAL_STORE_BYTES_FIXED STARCAL_STORE_BYTES_FIXED_10x10
#elif STARCAL_C_CAPACITY == 16
#define STARCAL_STORE_BYTES_F64 STARCAL_STORE_BYTES_F64_16x16
#define STARCAL_STORE_BYTES_F32 STARCAL_STORE_BYTES_F32_16x16
#define STARCAL_STORE_BYTES_FIXED STARCAL_STORE_BYTES_FIXED_16x16
#elif STARCAL_C_CAPACITY == 32
#define STARCAL_STORE_BYTES_F64 STARCAL_STORE_BYTES_F64_32x32
#define STARCAL_STORE_BYTES_F32 STARCAL_STORE_BYTES_F32_32x32
#define STARCAL_STORE_BYTES_FIXED STARCAL_STORE_BYTES_FIXED_32x32
#else
#error "STARCAL_C_CAPACITY must be 10, 16 or 32 (mesh nodes per axis)"
#endif

/* Bytes of one frame's optics (sizeof the C++ FrameOptics<Scalar>): the
 * same on every supported target. */
#define STARCAL_OPTICS_BYTES_F64 192u
#define STARCAL_OPTICS_BYTES_F32 100u
#define STARCAL_OPTICS_BYTES_FIXED 104u

/* Largest batch one correct_many call processes (the C++ kMaxBatchStars). */
#define STARCAL_MAX_BATCH_STARS 4096u

/* Fixed point: value = raw * 2^-Q. */
#define STARCAL_Q16_ONE 65536
#define STARCAL_Q30_ONE 1073741824

/* The storage of a store: raw bytes, aligned for its widest member (8). */
typedef union starcal_store_f64 {
  unsigned char bytes[STARCAL_STORE_BYTES_F64];
  double align_double;
  uint64_t align_u64;
} starcal_store_f64;
typedef union starcal_store_f32 {
  unsigned char bytes[STARCAL_STORE_BYTES_F32];
  double align_double;
  uint64_t align_u64;
} starcal_store_f32;
typedef union starcal_store_fixed {
  unsigned char bytes[STARCAL_STORE_BYTES_FIXED];
  double align_double;
  uint64_t align_u64;
} starcal_store_fixed;

/* The optics of one frame at one temperature (the table's temperature
 * model evaluated once): caller-owned storage, filled by starcal_<S>_optics_at. */
typedef union starcal_optics_f64 {
  unsigned char bytes[STARCAL_OPTICS_BYTES_F64];
  double align_double;
  uint64_t align_u64;
} starcal_optics_f64;
typedef union starcal_optics_f32 {
  unsigned char bytes[STARCAL_OPTICS_BYTES_F32];
  uint32_t align_u32; /* its widest member is 4 bytes */
} starcal_optics_f32;
typedef union starcal_optics_fixed {
  unsigned char bytes[STARCAL_OPTICS_BYTES_FIXED];
  uint32_t align_u32; /* its widest member is 4 bytes */
} starcal_optics_fixed;

/* ---- status codes (values are part of the interface: telemetry) ---------- */

/* Result of init / load / activate / verify. */
typedef enum starcal_table_status {
  STARCAL_TABLE_OK = 0,
  STARCAL_TABLE_TOO_SHORT = 1,              /* shorter than the header, or than the size it declares */
  STARCAL_TABLE_BAD_MAGIC = 2,              /* not a starcal table */
  STARCAL_TABLE_BAD_VERSION = 3,            /* format version this runtime does not read */
  STARCAL_TABLE_BAD_SCALAR_KIND = 4,        /* unknown scalar kind, or width byte disagrees */
  STARCAL_TABLE_SIZE_MISMATCH = 5,          /* declared size differs from the dimensions' (init: store size) */
  STARCAL_TABLE_BAD_CRC = 6,                /* CRC-32 mismatch (in transit, or in RAM for verify) */
  STARCAL_TABLE_DIMENSION_OUT_OF_RANGE = 7, /* mesh or detector dimensions outside the format */
  STARCAL_TABLE_EXCEEDS_CAPACITY = 8,       /* mesh larger than STARCAL_C_CAPACITY */
  STARCAL_TABLE_NON_FINITE = 9,             /* a stored floating value is NaN or infinite */
  STARCAL_TABLE_OUT_OF_RANGE = 10,          /* a value outside its range (or unrepresentable in fixed point) */
  STARCAL_TABLE_BAD_MESH = 11,              /* folded / non-convex / wrongly ordered cell */
  STARCAL_TABLE_LOOKUP_UNBOUNDED = 12,      /* the index guess is too poor for the bounded cell walk */
  STARCAL_TABLE_RESERVED_NONZERO = 13,      /* a reserved field or Q byte is not what the kind requires */
  STARCAL_TABLE_NO_ACTIVE_TABLE = 14,       /* verify with no table (or a null store) */
  STARCAL_TABLE_SLOT_BUSY = 15,             /* a reader still uses the slot a load would overwrite: retry */
  STARCAL_TABLE_NOTHING_TO_ACTIVATE = 16,   /* activate without a validated load */
  STARCAL_TABLE_BAD_BLOCK = 17,             /* an optional block overruns, repeats, is missing or has the wrong size */
  STARCAL_TABLE_UNKNOWN_BLOCK = 18,         /* a block this runtime does not know is marked "must understand" */
  STARCAL_TABLE_BAD_ALIGNMENT = 19          /* init / optics_at: the caller's storage is not aligned for it */
} starcal_table_status;
/* How many table status values there are (0 .. STARCAL_TABLE_STATUS_COUNT - 1). */
#define STARCAL_TABLE_STATUS_COUNT 20

/* Per-star status: bit flags, several may hold at once; 0 = ok. */
typedef enum starcal_star_flag {
  STARCAL_STAR_OK = 0,
  STARCAL_STAR_EXTRAPOLATED = 1,  /* outside the node mesh: border cell by clamped index */
  STARCAL_STAR_FLAGGED_CELL = 2,  /* the cell has a synthesised corner or is disabled */
  STARCAL_STAR_OFF_DETECTOR = 4,  /* centroid outside the detector: corrected at the nearest box point */
  STARCAL_STAR_NON_FINITE = 8,    /* NaN/inf input: the zero vector */
  STARCAL_STAR_NO_TABLE = 16,     /* no active table (or optics of another table): the zero vector */
  STARCAL_STAR_NUMERICAL_FAULT = 32, /* the arithmetic gave no finite unit vector: do not use */
  STARCAL_STAR_TEMPERATURE_OUTSIDE_CALIBRATION = 64, /* the frame's temperature was clamped to the table's range */
  STARCAL_STAR_REFERENCE_TEMPERATURE = 128 /* a table with a temperature model corrected without optics: the
                                              answer at its reference temperature (use _correct_in_frame) */
} starcal_star_flag;
/* How many star flag bits there are (bits 0 .. STARCAL_STAR_FLAG_COUNT - 1). */
#define STARCAL_STAR_FLAG_COUNT 8

/* Name of a table status ("ok", "bad_crc", ...; "unknown" for a value outside
 * the enumeration): static storage, never NULL. */
const char* starcal_table_status_name(starcal_table_status status);
/* Name of ONE star flag ("ok" for 0, "extrapolated", ...; "unknown" for a
 * value that is not exactly one flag): static storage, never NULL. */
const char* starcal_star_flag_name(starcal_star_flag flag);

/* ---- one corrected star -------------------------------------------------- */

/* x_px, y_px: the corrected centroid; vx, vy, vz: the unit star vector in the
 * sensor frame; status: starcal_star_flag bits. */
typedef struct starcal_star_f64 {
  double x_px, y_px;
  double vx, vy, vz;
  uint8_t status;
  uint8_t reserved[7]; /* 0: the padding spelled out (no hidden bytes, -Wpadded) */
} starcal_star_f64;
typedef struct starcal_star_f32 {
  float x_px, y_px;
  float vx, vy, vz;
  uint8_t status;
  uint8_t reserved[3]; /* 0 */
} starcal_star_f32;
typedef struct starcal_star_fixed {
  int32_t x_q16, y_q16;         /* pixels, Q16 */
  int32_t vx_q30, vy_q30, vz_q30; /* unit vector, Q30 */
  uint8_t status;
  uint8_t reserved[3]; /* 0 */
} starcal_star_fixed;

/* ---- a star's weight (tables with a star-weight block) --------------------
 * starcal_<S>_correct_weighted corrects like starcal_<S>_correct (the same
 * star, bit for bit) and fills `sigma` with the 1 sigma error of the star's
 * direction per sensor axis, read from the cell it was corrected in: arcsec
 * (f64, f32) or arcsec in Q16 (fixed); the three agree exactly. Attitude
 * determination weighs the star by 1/sigma^2 (one weight per star:
 * sigma^2 = (x^2 + y^2) / 2). No sigma -- a table without the block, a
 * non-finite centroid, no active table -- gives 0 in both and has_sigma = 0
 * (never a NaN); with one, has_sigma = 1 and both are > 0. */
typedef struct starcal_sigma_f64 {
  double x_arcsec, y_arcsec;
  uint8_t has_sigma;
  uint8_t reserved[7]; /* 0 */
} starcal_sigma_f64;
typedef struct starcal_sigma_f32 {
  float x_arcsec, y_arcsec;
  uint8_t has_sigma;
  uint8_t reserved[3]; /* 0 */
} starcal_sigma_f32;
typedef struct starcal_sigma_fixed {
  int32_t x_q16, y_q16; /* arcsec, Q16 */
  uint8_t has_sigma;
  uint8_t reserved[3]; /* 0 */
} starcal_sigma_fixed;
/* ---- per-frame temperature ------------------------------------------------
 * A table with a temperature model (a thermal block) corrects each frame at
 * that frame's temperature. Once per frame, the writer of the frame calls
 *     starcal_<S>_optics_at(store, t, &optics)
 * which evaluates the ACTIVE table's optics at t (°C; the fixed-point
 * runtime: °C in Q16) into the caller's `optics`; then every star of the
 * frame goes through starcal_<S>_correct_in_frame / _correct_many_in_frame.
 *   - t beyond the table's calibrated range by more than its margin (5 °C,
 *     docs/conventions.md): the optics at the nearest end of the widened
 *     range, and every star gets STARCAL_STAR_TEMPERATURE_OUTSIDE_CALIBRATION;
 *   - t NaN or infinite: STARCAL_TABLE_NON_FINITE, `optics` unchanged (the
 *     previous temperature stays in force);
 *   - no active table (or a NULL store / optics): STARCAL_TABLE_NO_ACTIVE_TABLE;
 *   - a table without a temperature model: its own optics at any t, no bit.
 * Optics belong to the table they were made from: after an activate, a star
 * corrected with older optics gets the zero vector and STARCAL_STAR_NO_TABLE
 * (make them again). starcal_<S>_correct / _correct_many correct with the
 * table's own optics (those at its reference temperature) and, on a table
 * with a temperature model, flag every star
 * STARCAL_STAR_REFERENCE_TEMPERATURE (the vector is still that answer).
 */

/* ---- the active table, for housekeeping telemetry ------------------------
 * starcal_<S>_table_info(store, &info) fills `info` from the ACTIVE table:
 * STARCAL_TABLE_OK, or STARCAL_TABLE_NO_ACTIVE_TABLE (no table, NULL store
 * or NULL info; `info` unchanged). Integers only (the C++ TableIdentity,
 * starcal/flight/table_identity.hpp, field for field). */
typedef struct starcal_table_info {
  uint32_t crc32;                 /* CRC-32 of the packed table (export-c's NAME_CRC32, inspect's crc32) */
  uint32_t total_bytes;           /* size of the packed table */
  int32_t thermal_lo_q16;         /* temperature model: calibrated range, degC in Q16 (0 without a model) */
  int32_t thermal_hi_q16;
  int32_t thermal_reference_q16;  /* its reference temperature, degC in Q16 */
  uint16_t format_version;        /* 1: no blocks; 2: with optional blocks */
  uint16_t nx, ny;                /* mesh nodes per axis */
  uint16_t detector_width, detector_height;
  uint16_t scurve_bins;           /* 0: no S-curve block */
  uint16_t activations;           /* activations of this store since init, modulo 65536 */
  uint8_t scalar_kind;            /* 1 f64, 2 f32, 3 fixed */
  uint8_t slot;                   /* the store slot holding it (0 or 1) */
  uint8_t thermal_order;          /* 0: no temperature model; 1 or 2 */
  uint8_t exact_lookup;           /* 1: the mesh has a cell that is not well-conditioned (folded, nearly straight
                                     at a corner, an edge under about 1/32 px), so every star's cell is found by
                                     the exact integer lookup, the same in every scalar (slower per star; no
                                     lookup grid); 0: the lookup grid and the floating edge tests */
  uint16_t scurve_phase_slope_q8; /* S-curve's largest phase slope s, px per px in Q8 (rounded up; 0: none):
                                     a centroid's rounding before the correction costs at most (1 + s) times it */
} starcal_table_info;

/* ---- functions, per scalar ------------------------------------------------
 * init          constructs an empty store in `store`; store_bytes must be
 *               sizeof *store (else STARCAL_TABLE_SIZE_MISMATCH, nothing done)
 *               and `store` aligned as a starcal_store_<S> (8 bytes; else
 *               STARCAL_TABLE_BAD_ALIGNMENT, nothing done: storage from a
 *               byte pool or a packed section may not be).
 * load          decodes `len` bytes of a packed table into the inactive slot.
 * activate      switches to the loaded table.
 * load_and_activate  load, then activate when the load succeeded (the
 *               status of the first step that failed). STARCAL_TABLE_SLOT_BUSY
 *               returns at once, nothing changed: see "Table busy" below.
 * verify        STARCAL_TABLE_OK while the active table is intact.
 * correct       one centroid; returns out's status flags. With no active
 *               table (or a NULL store): the zero vector and
 *               STARCAL_STAR_NO_TABLE.
 * correct_many  min(count, STARCAL_MAX_BATCH_STARS) centroids x[k], y[k] into
 *               out[k] against one table; returns how many were processed.
 *               With no active table, each of them gets the zero vector and
 *               STARCAL_STAR_NO_TABLE. A NULL store, x, y or out: returns 0
 *               and writes nothing.
 * A NULL store is refused: STARCAL_TABLE_NO_ACTIVE_TABLE / STARCAL_STAR_NO_TABLE.
 *
 * Table busy. A load never waits: when a reader (a correct call, or an
 * optics_at) still pins the slot the load would overwrite, it returns
 * STARCAL_TABLE_SLOT_BUSY at once and changes nothing. A pin lasts one call
 * of a reader (at most one correct_many batch). On a single core, a table
 * manager task of HIGHER priority than a reader that it preempted inside
 * such a call must not retry in a loop: the reader cannot run to drop its
 * pin while the manager spins, so the loop never ends. Retry on the
 * manager's next activation instead (its next cycle, or a delay of at least
 * one reader call), or run the table manager below the readers' priority.
 * Readers never wait either: a correct call that meets a switch in progress
 * retries a fixed, small number of times (then STARCAL_STAR_NO_TABLE).
 */
starcal_table_status starcal_f64_init(starcal_store_f64* store, size_t store_bytes);
starcal_table_status starcal_f64_load(starcal_store_f64* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_f64_activate(starcal_store_f64* store);
starcal_table_status starcal_f64_load_and_activate(starcal_store_f64* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_f64_table_info(const starcal_store_f64* store, starcal_table_info* info);
starcal_table_status starcal_f64_verify(const starcal_store_f64* store);
uint8_t starcal_f64_correct(const starcal_store_f64* store, double x_px, double y_px, starcal_star_f64* out);
uint8_t starcal_f64_correct_weighted(const starcal_store_f64* store, double x_px, double y_px,
                                   starcal_star_f64* out, starcal_sigma_f64* sigma);
size_t starcal_f64_correct_many(const starcal_store_f64* store, const double* x_px, const double* y_px,
                                size_t count, starcal_star_f64* out);
starcal_table_status starcal_f64_optics_at(const starcal_store_f64* store, double t_c, starcal_optics_f64* optics);
uint8_t starcal_f64_correct_in_frame(const starcal_store_f64* store, const starcal_optics_f64* optics, double x_px, double y_px,
                                  starcal_star_f64* out);
size_t starcal_f64_correct_many_in_frame(const starcal_store_f64* store, const starcal_optics_f64* optics,
                                       const double* x_px, const double* y_px, size_t count, starcal_star_f64* out);

starcal_table_status starcal_f32_init(starcal_store_f32* store, size_t store_bytes);
starcal_table_status starcal_f32_load(starcal_store_f32* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_f32_activate(starcal_store_f32* store);
starcal_table_status starcal_f32_load_and_activate(starcal_store_f32* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_f32_table_info(const starcal_store_f32* store, starcal_table_info* info);
starcal_table_status starcal_f32_verify(const starcal_store_f32* store);
uint8_t starcal_f32_correct(const starcal_store_f32* store, float x_px, float y_px, starcal_star_f32* out);
uint8_t starcal_f32_correct_weighted(const starcal_store_f32* store, float x_px, float y_px,
                                   starcal_star_f32* out, starcal_sigma_f32* sigma);
size_t starcal_f32_correct_many(const starcal_store_f32* store, const float* x_px, const float* y_px,
                                size_t count, starcal_star_f32* out);
starcal_table_status starcal_f32_optics_at(const starcal_store_f32* store, float t_c, starcal_optics_f32* optics);
uint8_t starcal_f32_correct_in_frame(const starcal_store_f32* store, const starcal_optics_f32* optics, float x_px, float y_px,
                                  starcal_star_f32* out);
size_t starcal_f32_correct_many_in_frame(const starcal_store_f32* store, const starcal_optics_f32* optics,
                                       const float* x_px, const float* y_px, size_t count, starcal_star_f32* out);

starcal_table_status starcal_fixed_init(starcal_store_fixed* store, size_t store_bytes);
starcal_table_status starcal_fixed_load(starcal_store_fixed* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_fixed_activate(starcal_store_fixed* store);
starcal_table_status starcal_fixed_load_and_activate(starcal_store_fixed* store, const uint8_t* bytes, size_t len);
starcal_table_status starcal_fixed_table_info(const starcal_store_fixed* store, starcal_table_info* info);
starcal_table_status starcal_fixed_verify(const starcal_store_fixed* store);
uint8_t starcal_fixed_correct(const starcal_store_fixed* store, int32_t x_q16, int32_t y_q16,
                              starcal_star_fixed* out);
uint8_t starcal_fixed_correct_weighted(const starcal_store_fixed* store, int32_t x_q16, int32_t y_q16,
                                   starcal_star_fixed* out, starcal_sigma_fixed* sigma);
size_t starcal_fixed_correct_many(const starcal_store_fixed* store, const int32_t* x_q16, const int32_t* y_q16,
                                  size_t count, starcal_star_fixed* out);
starcal_table_status starcal_fixed_optics_at(const starcal_store_fixed* store, int32_t t_q16, starcal_optics_fixed* optics);
uint8_t starcal_fixed_correct_in_frame(const starcal_store_fixed* store, const starcal_optics_fixed* optics, int32_t x_q16, int32_t y_q16,
                                  starcal_star_fixed* out);
size_t starcal_fixed_correct_many_in_frame(const starcal_store_fixed* store, const starcal_optics_fixed* optics,
                                       const int32_t* x_q16, const int32_t* y_q16, size_t count, starcal_star_fixed* out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* STARCAL_FLIGHT_STARCAL_H */
