/* A C firmware application whose table comes from `starcal export-c
 * --source --section .starcal_tables --align 64` (golden/placed_f32.[ch]): the
 * array is defined once, in placed_f32.c, and this file only includes the
 * declaring header. It loads the table through the C interface and checks
 * the first golden centroids bit for bit; the ctest c_api.table_section then
 * reads the linked image (objdump) for the array's section and alignment. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "starcal/flight/starcal.h"

#include "golden/golden_types.h"
#include "golden/placed_f32.h"
#include "golden/stars_f32.h"

#define N_CHECKED 16

static starcal_store_f32 store;

static uint32_t bits(float v) {
  uint32_t u;
  memcpy(&u, &v, sizeof u);
  return u;
}

int main(void) {
  int failed = 0;
  int k;
  printf("placed table at %p, %u bytes\n", (const void*)starcal_placed_table_f32, (unsigned)starcal_placed_table_f32_size);
  if (starcal_f32_init(&store, sizeof store) != STARCAL_TABLE_OK ||
      starcal_f32_load(&store, starcal_placed_table_f32, starcal_placed_table_f32_size) != STARCAL_TABLE_OK ||
      starcal_f32_activate(&store) != STARCAL_TABLE_OK) {
    printf("FAIL the placed table does not load\n0 passed, 1 failed\n");
    return 1;
  }
  for (k = 0; k < N_CHECKED; ++k) {
    const starcal_golden_star* g = &starcal_golden_stars_f32[k];
    starcal_star_f32 s;
    const uint8_t st = starcal_f32_correct(&store, (float)g->x_px, (float)g->y_px, &s);
    if (st != g->status || bits(s.vx) != bits((float)g->vx) || bits(s.vy) != bits((float)g->vy) ||
        bits(s.vz) != bits((float)g->vz)) {
      printf("FAIL star %d\n", k);
      ++failed;
    }
  }
  printf("%d passed, %d failed\n", N_CHECKED - failed, failed);
  return failed;
}
