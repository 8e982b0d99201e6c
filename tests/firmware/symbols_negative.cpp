// Negative control for check-symbols.cmake: this image uses the heap, so the
// check must fail on it (ctest WILL_FAIL). Proves the check can see malloc.
#include <cstdlib>
int main() {
  void* volatile p = std::malloc(16);
  std::free(p);
  return 0;
}
