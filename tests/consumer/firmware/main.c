/* The application of the vendored-build example (tests/consumer/firmware):
 * C only, through starcal/flight/starcal.h. Loads the exported table, checks
 * it, corrects one centroid; exits 0 when all of it worked. */
#include <stdio.h>

#include "calibration_table.h"
#include "starcal/flight/starcal.h"

static starcal_store_f32 store; /* two table slots, in .bss */

int main(void) {
  starcal_star_f32 star;
  starcal_table_status st = starcal_f32_init(&store, sizeof store);
  if (st == STARCAL_TABLE_OK) st = starcal_f32_load(&store, calibration_table, calibration_table_size);
  if (st == STARCAL_TABLE_OK) st = starcal_f32_activate(&store);
  if (st == STARCAL_TABLE_OK) st = starcal_f32_verify(&store);
  if (st != STARCAL_TABLE_OK) {
    printf("table refused: %s\n", starcal_table_status_name(st));
    return 1;
  }
  starcal_f32_correct(&store, 512.25f, 300.5f, &star);
  printf("centroid (512.25, 300.5) -> L = (%.6f, %.6f, %.6f), status %u\n", (double)star.vx, (double)star.vy,
         (double)star.vz, (unsigned)star.status);
  return (star.status == STARCAL_STAR_OK && star.vz > 0.9f) ? 0 : 1;
}
