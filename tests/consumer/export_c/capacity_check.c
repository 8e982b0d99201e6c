/* A firmware file that states the capacity of its table store: the build
 * stops when the table `starcal export-c` wrote does not fit it. Compiled by
 * the ctests export_c.capacity_* with -DSTORE_NODES=N (nodes per axis) as
 * C89, C11 and C++ (the golden f32 table has a 10 x 10 mesh). */
#include "golden/table_f32.h"

starcal_golden_table_f32_REQUIRE_CAPACITY(STORE_NODES, STORE_NODES);

int capacity_check_kind(void) { return starcal_golden_table_f32_KIND; }
