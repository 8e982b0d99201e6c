// Zero allocations in load, activate, verify, correct and batch correct:
// global operator new/delete are replaced and counted, and on
// glibc malloc/calloc/realloc/free too (glibc has no malloc hooks any more,
// so the executable interposes them and forwards to __libc_*). Counting is
// only armed inside the measured window.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocs{0};
void note() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void* operator new(std::size_t n) {
  note();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n) {
  note();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept {
  if (p != nullptr) note();
  std::free(p);
}
void operator delete[](void* p) noexcept {
  if (p != nullptr) note();
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  if (p != nullptr) note();
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  if (p != nullptr) note();
  std::free(p);
}

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define STARCAL_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr) note();
  __libc_free(p);
}
}
#endif

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

template <typename Scalar>
long count_allocations(sc::ScalarKind kind, bool scurve = false, bool thermal = false) {
  static sf::TableStore<Scalar, 16, 16> store;
  using Out = sf::CorrectedStar<Scalar, typename sf::TableRepr<Scalar>::Vec>;
  static Scalar xs[256], ys[256];
  static Out out[256];
  static sf::StarFrame<Scalar, 256> frame;
  const auto bytes = st::pack(thermal ? st::default_thermal_model() : (scurve ? st::default_scurve_model() : st::default_model()),
                              kind);  // allocates: outside the window
  for (int k = 0; k < 256; ++k) {
    const double x = 3.7 * k, y = 1023.0 - 3.9 * k;
    if constexpr (std::is_same<Scalar, sf::FixedPx>::value) {
      xs[k] = sf::fixed_from_double<16>(x);
      ys[k] = sf::fixed_from_double<16>(y);
    } else {
      xs[k] = static_cast<Scalar>(x);
      ys[k] = static_cast<Scalar>(y);
    }
  }
  g_allocs = 0;
  g_armed = true;
  bool ok = store.load(bytes.data(), bytes.size()) == sc::TableStatus::kOk;
  ok = ok && store.activate() == sc::TableStatus::kOk;
  ok = ok && store.verify() == sc::TableStatus::kOk;
  ok = ok && store.load_and_activate(bytes.data(), bytes.size()) == sc::TableStatus::kOk;
  {
    auto reader = store.acquire();
    ok = ok && static_cast<bool>(reader);
    if (reader) {
      const auto one = sf::correct_star(*reader.table(), xs[10], ys[10]);
      // (a table with a temperature model corrected without optics: flagged as such)
      ok = ok && one.status == (reader.table()->thermal.order != 0 ? sc::kStarReferenceTemperature : sc::kStarOk);
      ok = ok && sf::correct_batch(*reader.table(), xs, ys, 256, out) == 256u;
      ok = ok && sf::correct_frame(*reader.table(), xs, ys, 256, frame) == 256u;
      // The per-frame optics and the corrections that use them.
      static sf::FrameOptics<Scalar> optics;
      Scalar t_c{};
      if constexpr (std::is_same<Scalar, sf::FixedPx>::value) {
        t_c = sf::fixed_from_double<16>(41.5);
      } else {
        t_c = static_cast<Scalar>(41.5);
      }
      ok = ok && sf::optics_at(*reader.table(), t_c, optics) == sc::TableStatus::kOk;
      ok = ok && sf::correct_star(*reader.table(), optics, xs[10], ys[10]).status == 0u;
      ok = ok && sf::correct_batch(*reader.table(), optics, xs, ys, 256, out) == 256u;
      ok = ok && sf::correct_frame(*reader.table(), optics, xs, ys, 256, frame) == 256u;
    }
  }
  ok = ok && store.verify() == sc::TableStatus::kOk;
  g_armed = false;
  EXPECT_TRUE(ok);
  return g_allocs.load();
}

}  // namespace

TEST(Allocation, CounterSeesAllocations) {
  g_allocs = 0;
  g_armed = true;
  int* p = new int(3);
  delete p;
#ifdef STARCAL_COUNT_MALLOC
  void* volatile q = std::malloc(16);
  std::free(q);
#endif
  g_armed = false;
  EXPECT_GE(g_allocs.load(), 2);
}

TEST(Allocation, NoneInLoadActivateVerifyCorrectBatchFrame) {
  EXPECT_EQ(count_allocations<double>(sc::ScalarKind::kF64), 0);
  EXPECT_EQ(count_allocations<float>(sc::ScalarKind::kF32), 0);
  EXPECT_EQ(count_allocations<sf::FixedPx>(sc::ScalarKind::kFixed), 0);
  EXPECT_EQ(count_allocations<sf::FixedPx>(sc::ScalarKind::kF64), 0);
}

TEST(Allocation, NoneWithAnScurveBlock) {
  EXPECT_EQ(count_allocations<double>(sc::ScalarKind::kF64, true), 0);
  EXPECT_EQ(count_allocations<float>(sc::ScalarKind::kF32, true), 0);
  EXPECT_EQ(count_allocations<sf::FixedPx>(sc::ScalarKind::kFixed, true), 0);
}

TEST(Allocation, NoneWithAThermalBlock) {
  EXPECT_EQ(count_allocations<double>(sc::ScalarKind::kF64, false, true), 0);
  EXPECT_EQ(count_allocations<float>(sc::ScalarKind::kF32, false, true), 0);
  EXPECT_EQ(count_allocations<sf::FixedPx>(sc::ScalarKind::kFixed, false, true), 0);
  EXPECT_EQ(count_allocations<sf::FixedPx>(sc::ScalarKind::kF64, false, true), 0);
}
