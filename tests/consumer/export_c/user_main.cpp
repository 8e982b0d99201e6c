// The C++ translation unit: includes the same header, loads the table into
// the runtime, and checks that all three units see one array (one address).
#include <cstdio>

#include "starcal/flight/runtime.hpp"
#include "table.h"

extern "C" const void* table_seen_by_a(size_t* size);
extern "C" const void* table_seen_by_b(size_t* size);

namespace {
starcal::flight::TableStore<float, 16, 16> store;
}

int main() {
  size_t na = 0, nb = 0;
  const void* a = table_seen_by_a(&na);
  const void* b = table_seen_by_b(&nb);
  const void* c = fw_table;
  std::printf("fw_table: C %p %p, C++ %p; %zu bytes, fw_table_LEN %u\n", a, b, c, fw_table_size,
              static_cast<unsigned>(fw_table_LEN));
  if (a != c || b != c || na != fw_table_size || nb != fw_table_size || fw_table_size != fw_table_LEN) return 1;
  const auto st = store.load_and_activate(fw_table, fw_table_size);
  std::printf("load: %s\n", starcal::common::table_status_name(st));
  return st == starcal::common::TableStatus::kOk ? 0 : 1;
}
