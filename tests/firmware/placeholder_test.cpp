// Placeholder firmware test: proves the toolchain, the semihosting harness
// and the exit status end to end before the golden-vector checks exist.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "harness.hpp"

int main() {
  starcal::fwtest::Harness h;
  const std::uint32_t one = 1;
  unsigned char b0 = 0;
  std::memcpy(&b0, &one, 1);
  const bool little = (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
  h.check(b0 == (little ? 1 : 0), "byte order as the compiler says");
  volatile double x = 2.0;
  h.check(std::fabs(std::sqrt(x) * std::sqrt(x) - 2.0) < 1e-15, "double sqrt");
  volatile float xf = 2.0f;
  h.check(std::fabs(std::sqrt(xf) * std::sqrt(xf) - 2.0f) < 1e-6f, "float sqrt");
  std::int64_t p = static_cast<std::int64_t>(0x7fffffff) * 3;
  h.check((p >> 1) == 3221225470LL, "64-bit product");
  return h.finish();
}
