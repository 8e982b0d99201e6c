/* The golden-vector check through the C interface, in C99 alone: the
 * application of a C firmware image (Cortex-M7, Cortex-M3 under QEMU) and the
 * host's pure-C test (gcc -std=c99 -pedantic -Werror). It embeds the golden
 * tables written by `starcal export-c` (this translation unit holds their one
 * definition), loads each into a caller-owned store, and checks every golden
 * centroid against the host's results:
 *   status exactly; f64 within 1e-12 per component; f32 bit for bit (the
 *   golden double values rounded to float); fixed point bit for bit (the
 *   golden values rounded to Q30), as the C++ firmware test does.
 * Prints "N passed, N failed" and returns the failure count (QEMU's exit
 * status). Which kinds run: STARCAL_GOLDEN_F64/_F32/_FIXED and
 * STARCAL_GOLDEN_F32_LIMIT (0 = all), as for the C++ image. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "starcal/flight/starcal.h"

#include "golden/golden_types.h"
#include "golden/stars_f64.h"
#if STARCAL_GOLDEN_F64
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#endif
#if STARCAL_GOLDEN_F32
#include "golden/stars_f32.h"
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"
#endif
#if STARCAL_GOLDEN_FIXED
#include "golden/stars_fixed.h"
#define starcal_golden_table_fixed_IMPLEMENTATION
#include "golden/table_fixed.h"
#endif

#ifndef STARCAL_GOLDEN_F32_LIMIT
#define STARCAL_GOLDEN_F32_LIMIT 0
#endif

#define N_STARS (sizeof starcal_golden_stars_f64 / sizeof starcal_golden_stars_f64[0])

static int passed;
static int failed;

static void check(int ok, const char* what, int index) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    if (failed <= 20) printf("FAIL %s [%d]\n", what, index);
  }
}

static uint32_t f32_bits(float v) {
  uint32_t u;
  memcpy(&u, &v, sizeof u);
  return u;
}

/* The runtime's rounding of a double to Q fraction bits (fixed_from_double:
 * nearest, halves away from zero). */
static int32_t to_q(double v, int q) { return (int32_t)round(ldexp(v, q)); }

/* Caller-owned stores, in .bss. */
#if STARCAL_GOLDEN_F64
static starcal_store_f64 store_f64;
#endif
#if STARCAL_GOLDEN_F32
static starcal_store_f32 store_f32;
#endif
#if STARCAL_GOLDEN_FIXED
static starcal_store_fixed store_fixed;
#endif

#if STARCAL_GOLDEN_F64
static void check_f64(void) {
  size_t k;
  check(starcal_f64_init(&store_f64, sizeof store_f64) == STARCAL_TABLE_OK, "f64: init", -1);
  check(starcal_f64_load(&store_f64, starcal_golden_table_f64, starcal_golden_table_f64_size) == STARCAL_TABLE_OK,
        "f64: load", -1);
  check(starcal_f64_activate(&store_f64) == STARCAL_TABLE_OK, "f64: activate", -1);
  check(starcal_f64_verify(&store_f64) == STARCAL_TABLE_OK, "f64: verify", -1);
  for (k = 0; k < N_STARS; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_f64[k];
    starcal_star_f64 s;
    const uint8_t st = starcal_f64_correct(&store_f64, g->x_px, g->y_px, &s);
    check(st == g->status && s.status == g->status, "f64: status", (int)k);
    check(fabs(s.vx - g->vx) <= 1e-12 && fabs(s.vy - g->vy) <= 1e-12 && fabs(s.vz - g->vz) <= 1e-12,
          "f64: vector vs host double", (int)k);
  }
}
#endif

#if STARCAL_GOLDEN_F32
static float xs32[N_STARS], ys32[N_STARS];
static starcal_star_f32 many32[N_STARS];
static void check_f32(size_t limit) {
  const size_t n = (limit == 0 || limit > N_STARS) ? N_STARS : limit;
  size_t k;
  check(starcal_f32_init(&store_f32, sizeof store_f32) == STARCAL_TABLE_OK, "f32: init", -1);
  check(starcal_f32_load(&store_f32, starcal_golden_table_f32, starcal_golden_table_f32_size) == STARCAL_TABLE_OK,
        "f32: load", -1);
  check(starcal_f32_activate(&store_f32) == STARCAL_TABLE_OK, "f32: activate", -1);
  for (k = 0; k < n; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_f32[k];
    starcal_star_f32 s;
    xs32[k] = (float)g->x_px;
    ys32[k] = (float)g->y_px;
    check(starcal_f32_correct(&store_f32, xs32[k], ys32[k], &s) == g->status, "f32: status", (int)k);
    check(f32_bits(s.vx) == f32_bits((float)g->vx) && f32_bits(s.vy) == f32_bits((float)g->vy) &&
              f32_bits(s.vz) == f32_bits((float)g->vz),
          "f32: vector bit-identical to x86-64", (int)k);
  }
  check(starcal_f32_correct_many(&store_f32, xs32, ys32, n, many32) == n, "f32: many count", -1);
  for (k = 0; k < n; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_f32[k];
    check(many32[k].status == g->status && f32_bits(many32[k].vx) == f32_bits((float)g->vx) &&
              f32_bits(many32[k].vy) == f32_bits((float)g->vy) && f32_bits(many32[k].vz) == f32_bits((float)g->vz),
          "f32: many == golden", (int)k);
  }
}
#endif

#if STARCAL_GOLDEN_FIXED
static int32_t xq[N_STARS], yq[N_STARS];
static starcal_star_fixed manyq[N_STARS];
static void check_fixed(void) {
  size_t k;
  check(starcal_fixed_init(&store_fixed, sizeof store_fixed) == STARCAL_TABLE_OK, "fixed: init", -1);
  check(starcal_fixed_load(&store_fixed, starcal_golden_table_fixed, starcal_golden_table_fixed_size) ==
            STARCAL_TABLE_OK,
        "fixed: load", -1);
  check(starcal_fixed_activate(&store_fixed) == STARCAL_TABLE_OK, "fixed: activate", -1);
  for (k = 0; k < N_STARS; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_fixed[k];
    starcal_star_fixed s;
    xq[k] = to_q(g->x_px, 16);
    yq[k] = to_q(g->y_px, 16);
    check(starcal_fixed_correct(&store_fixed, xq[k], yq[k], &s) == g->status, "fixed: status", (int)k);
    check(s.vx_q30 == to_q(g->vx, 30) && s.vy_q30 == to_q(g->vy, 30) && s.vz_q30 == to_q(g->vz, 30),
          "fixed: vector bit-identical to x86-64", (int)k);
  }
  check(starcal_fixed_correct_many(&store_fixed, xq, yq, N_STARS, manyq) == N_STARS, "fixed: many count", -1);
  for (k = 0; k < N_STARS; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_fixed[k];
    check(manyq[k].status == g->status && manyq[k].vx_q30 == to_q(g->vx, 30) && manyq[k].vy_q30 == to_q(g->vy, 30) &&
              manyq[k].vz_q30 == to_q(g->vz, 30),
          "fixed: many == golden", (int)k);
  }
}
#endif

int main(void) {
  printf("starcal C interface golden test: %d query centroids, capacity %d\n", (int)N_STARS, STARCAL_C_CAPACITY);
  check(strcmp(starcal_table_status_name(STARCAL_TABLE_BAD_CRC), "bad_crc") == 0, "status name", -1);
  /* 200 and -1: no enumerator (an enum may be one byte wide, as with arm-none-eabi) */
  check(strcmp(starcal_table_status_name((starcal_table_status)200), "unknown") == 0, "status name of 200", -1);
  check(strcmp(starcal_table_status_name((starcal_table_status)-1), "unknown") == 0, "status name of -1", -1);
#if STARCAL_GOLDEN_F64
  check_f64();
#endif
#if STARCAL_GOLDEN_F32
  check_f32(STARCAL_GOLDEN_F32_LIMIT);
#endif
#if STARCAL_GOLDEN_FIXED
  check_fixed();
#endif
  printf("%d passed, %d failed\n", passed, failed);
  return failed > 125 ? 125 : failed;
}
