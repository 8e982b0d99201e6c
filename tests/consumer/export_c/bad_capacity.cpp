// A store of an impossible capacity (-DSTORE_NODES=1 or 200): the ctests
// export_c.bad_capacity_* expect the compiler's first word on it to be the
// runtime's static_assert message, not an error deep inside the templates.
#include "starcal/flight/runtime.hpp"

static starcal::flight::TableStore<float, STORE_NODES, STORE_NODES> store;

int main() { return store.has_active() ? 1 : 0; }
