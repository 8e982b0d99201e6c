/* One of three translation units (two C, one C++) that include the exported
 * header; each reports the address and size it sees. */
#include "table.h"

const void* table_seen_by_a(size_t* size) {
  *size = fw_table_size;
  return fw_table;
}
