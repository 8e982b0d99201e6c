/* Writes the golden f32 table (tests/firmware/golden/table_f32.h) back to a
 * packed table file, so that the consumer tests can run `starcal export-c`
 * on a real table without fitting one. Usage: dump_table OUT.bin */
#include <stdio.h>

#define starcal_golden_table_f32_IMPLEMENTATION
#include "table_f32.h"

int main(int argc, char** argv) {
  FILE* f;
  if (argc != 2) return 2;
  f = fopen(argv[1], "wb");
  if (f == NULL) return 1;
  if (fwrite(starcal_golden_table_f32, 1, starcal_golden_table_f32_size, f) != starcal_golden_table_f32_size) return 1;
  return fclose(f) == 0 ? 0 : 1;
}
