/* The second C translation unit; in the single-header form this is the one
 * that defines fw_table_IMPLEMENTATION (the build passes -DHOLDS_TABLE). */
#ifdef HOLDS_TABLE
#define fw_table_IMPLEMENTATION
#endif
#include "table.h"

const void* table_seen_by_b(size_t* size) {
  *size = fw_table_size;
  return fw_table;
}
