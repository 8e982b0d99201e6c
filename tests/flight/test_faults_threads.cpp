// Concurrency faults: a writer task offers bad tables (and, in the
// second test, switches between two good ones) while a reader task keeps
// correcting stars through TableStore::acquire(). The reader's answers are
// compared, bit for bit, with references computed before the threads start.
// Run under ThreadSanitizer by the `tsan` preset.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/runtime_scalars.hpp"
#include "support/synthetic_table.hpp"

namespace {

using namespace starcal;
using common::ScalarKind;
using common::TableStatus;

constexpr std::size_t kCap = 10;
constexpr int kStars = 48;

using starcal::testing::to_scalar;

template <typename S>
struct Frame {
  using Out = flight::CorrectedStar<S, typename flight::TableRepr<S>::Vec>;
  S x[kStars];
  S y[kStars];
  Out out[kStars];
};

template <typename S>
void make_frame(Frame<S>& f) {
  for (int k = 0; k < kStars; ++k) {
    f.x[k] = to_scalar<S>(2.0 + 21.3 * k);
    f.y[k] = to_scalar<S>(1019.0 - 20.7 * k + (k % 3) * 3.1);
  }
}

template <typename S>
bool same(const typename Frame<S>::Out& a, const typename Frame<S>::Out& b) {
  return std::memcmp(&a.x_px, &b.x_px, sizeof a.x_px) == 0 && std::memcmp(&a.y_px, &b.y_px, sizeof a.y_px) == 0 &&
         std::memcmp(&a.v, &b.v, sizeof a.v) == 0 && a.status == b.status;
}

std::vector<std::uint8_t> good_table(ScalarKind kind, double gain) {
  starcal::testing::RegularMesh s;
  s.nx = 7;
  s.ny = 6;
  s.poly_gain = gain;
  s.cell_gain = gain;
  return starcal::testing::pack(starcal::testing::regular_model(s), kind);
}

std::vector<std::vector<std::uint8_t>> bad_tables(ScalarKind kind) {
  std::vector<std::vector<std::uint8_t>> bad;
  const auto good = good_table(kind, 1.7);
  for (std::size_t k = 0; k < good.size(); k += 29) {  // stale CRC
    auto t = good;
    t[k] = static_cast<std::uint8_t>(t[k] ^ 0x81u);
    bad.push_back(t);
  }
  for (std::size_t len = 0; len < good.size(); len += 97) bad.emplace_back(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
  {
    starcal::testing::RegularMesh s;
    s.nx = static_cast<std::uint16_t>(kCap + 2);
    bad.push_back(starcal::testing::pack(starcal::testing::regular_model(s), kind));  // over capacity
  }
  {
    auto t = good;  // folded mesh, resealed: passes the CRC, fails the content checks
    const auto g = common::table_geometry(common::scalar_width(static_cast<std::uint8_t>(kind)), 7, 6);
    const std::size_t a = common::scalar_offset(g, g.node_x_index + 9), b = common::scalar_offset(g, g.node_x_index + 10);
    for (std::size_t k = 0; k < g.width; ++k) std::swap(t[a + k], t[b + k]);
    starcal::testing::reseal(t);
    bad.push_back(t);
  }
  return bad;
}

template <typename S>
class ThreadFaults : public ::testing::Test {};
using Scalars = ::testing::Types<double, float, flight::FixedPx>;
TYPED_TEST_SUITE(ThreadFaults, Scalars);

TYPED_TEST(ThreadFaults, BadLoadsNeverDisturbTheActiveTableWhileAReaderCorrects) {
  using S = TypeParam;
  using StoreT = flight::TableStore<S, kCap, kCap>;
  for (ScalarKind kind : {ScalarKind::kF64, ScalarKind::kFixed}) {
    auto store = std::make_unique<StoreT>();
    const auto good = good_table(kind, 1.0);
    ASSERT_EQ(store->load_and_activate(good.data(), good.size()), TableStatus::kOk);
    auto ref = std::make_unique<Frame<S>>();
    make_frame(*ref);
    flight::correct_batch(*store->active_unguarded(), ref->x, ref->y, kStars, ref->out);
    const auto bad = bad_tables(kind);

    std::atomic<bool> stop{false};
    std::atomic<long> frames{0}, mismatches{0}, no_table{0};
    std::thread reader([&] {
      auto f = std::make_unique<Frame<S>>();
      make_frame(*f);
      while (!stop.load() || frames.load() < 50) {
        const auto r = store->acquire();
        if (!r) {
          no_table.fetch_add(1);
          continue;
        }
        flight::correct_batch(*r.table(), f->x, f->y, kStars, f->out);
        for (int k = 0; k < kStars; ++k) {
          if (!same<S>(f->out[k], ref->out[k])) mismatches.fetch_add(1);
        }
        frames.fetch_add(1);
      }
    });
    while (frames.load() == 0) std::this_thread::yield();  // overlap with a running reader
    int refused = 0;
    for (int round = 0; round < 6; ++round) {
      for (const auto& b : bad) {
        if (store->load(b.data(), b.size()) != TableStatus::kOk) ++refused;
        EXPECT_EQ(store->activate(), TableStatus::kNothingToActivate);
        EXPECT_EQ(store->verify(), TableStatus::kOk);
      }
    }
    stop.store(true);
    reader.join();
    EXPECT_EQ(refused, static_cast<int>(6 * bad.size()));
    EXPECT_EQ(mismatches.load(), 0) << "the reader saw answers other than the active table's";
    EXPECT_EQ(no_table.load(), 0) << "the reader lost the active table";
    EXPECT_GE(frames.load(), 50);
  }
}

// Good tables switched under a reader: every frame the reader corrects is
// entirely one table's answers (never a half-loaded mix), and a load into a
// slot that a reader still pins is refused with kSlotBusy, touching nothing.
TYPED_TEST(ThreadFaults, SwitchingTablesUnderAReaderGivesWholeFramesOfOneTable) {
  using S = TypeParam;
  using StoreT = flight::TableStore<S, kCap, kCap>;
  auto store = std::make_unique<StoreT>();
  const auto ta = good_table(ScalarKind::kF64, 1.0);
  const auto tb = good_table(ScalarKind::kF32, -0.6);
  // References, each from a private store.
  auto ra = std::make_unique<Frame<S>>(), rb = std::make_unique<Frame<S>>();
  make_frame(*ra);
  make_frame(*rb);
  {
    auto s1 = std::make_unique<StoreT>();
    ASSERT_EQ(s1->load_and_activate(ta.data(), ta.size()), TableStatus::kOk);
    flight::correct_batch(*s1->active_unguarded(), ra->x, ra->y, kStars, ra->out);
    ASSERT_EQ(s1->load_and_activate(tb.data(), tb.size()), TableStatus::kOk);
    flight::correct_batch(*s1->active_unguarded(), rb->x, rb->y, kStars, rb->out);
  }
  std::uint32_t crc_a = 0, crc_b = 0;
  {
    const auto ga = common::table_geometry(8, 7, 6), gb = common::table_geometry(4, 7, 6);
    crc_a = common::get_u32(ta.data() + ga.crc_offset);
    crc_b = common::get_u32(tb.data() + gb.crc_offset);
  }
  ASSERT_EQ(store->load_and_activate(ta.data(), ta.size()), TableStatus::kOk);

  std::atomic<bool> stop{false};
  std::atomic<long> frames{0}, torn{0}, unknown{0};
  std::thread reader([&] {
    auto f = std::make_unique<Frame<S>>();
    make_frame(*f);
    while (!stop.load() || frames.load() < 50) {
      const auto r = store->acquire();
      if (!r) continue;
      const std::uint32_t id = r.table()->info.stored_crc;
      flight::correct_batch(*r.table(), f->x, f->y, kStars, f->out);
      const Frame<S>* ref = id == crc_a ? ra.get() : (id == crc_b ? rb.get() : nullptr);
      if (ref == nullptr) {
        unknown.fetch_add(1);
      } else {
        for (int k = 0; k < kStars; ++k) {
          if (!same<S>(f->out[k], ref->out[k])) {
            torn.fetch_add(1);
            break;
          }
        }
      }
      frames.fetch_add(1);
    }
  });
  while (frames.load() == 0) std::this_thread::yield();  // overlap with a running reader
  int switches = 0, busy = 0;
  for (int round = 0; round < 400; ++round) {
    const auto& t = (round % 2 == 0) ? tb : ta;
    const TableStatus st = store->load(t.data(), t.size());
    if (st == TableStatus::kSlotBusy) {
      ++busy;
      EXPECT_EQ(store->activate(), TableStatus::kNothingToActivate);
      std::this_thread::yield();
      continue;
    }
    ASSERT_EQ(st, TableStatus::kOk);
    ASSERT_EQ(store->activate(), TableStatus::kOk);
    ASSERT_EQ(store->verify(), TableStatus::kOk);
    ++switches;
  }
  stop.store(true);
  reader.join();
  EXPECT_EQ(torn.load(), 0) << "a frame mixed two tables";
  EXPECT_EQ(unknown.load(), 0);
  EXPECT_GT(switches, 0);
  this->RecordProperty("switches", switches);
  this->RecordProperty("slot_busy", busy);
}

}  // namespace
