// Negative control of check-no-constructors.cmake: a namespace-scope object
// with a dynamic initialiser, which must show up as an .init_array entry.
#include <cstdlib>

namespace {
struct FromEnvironment {
  FromEnvironment() : set(std::getenv("STARCAL_NEGATIVE_CONTROL") != nullptr) {}
  bool set;
};
FromEnvironment g_from_environment;
}  // namespace

bool starcal_negative_control_set() { return g_from_environment.set; }
