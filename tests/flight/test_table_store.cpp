// The double-buffered store: every single byte flipped and every truncation
// refused with the right status while the active table keeps giving the same
// answers; the scrub; the slot-busy rule. (The decoder's own statuses are
// tested in test_table_decoder.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;
using sc::TableStatus;

namespace {

using StoreD = sf::TableStore<double, 12, 12>;
using StoreQ = sf::TableStore<sf::FixedPx, 12, 12>;

/// The status a flip of byte `pos` must produce (header fields checked before the CRC).
bool flip_status_ok(std::size_t pos, TableStatus s) {
  namespace h = sc::hdr;
  if (pos < h::kVersion) return s == TableStatus::kBadMagic;
  if (pos < h::kKind) return s == TableStatus::kBadVersion;
  // f32 <-> fixed have the same width: the header is consistent, the CRC is not.
  if (pos == h::kKind) return s == TableStatus::kBadScalarKind || s == TableStatus::kBadCrc;
  if (pos < h::kTotalSize) return s == TableStatus::kBadScalarKind;
  if (pos < h::kDetWidth) return s == TableStatus::kTooShort || s == TableStatus::kSizeMismatch;
  if (pos >= h::kNx && pos < h::kQPx) {
    return s == TableStatus::kDimensionOutOfRange || s == TableStatus::kSizeMismatch ||
           s == TableStatus::kExceedsCapacity;
  }
  return s == TableStatus::kBadCrc;
}

const double kProbe[][2] = {{300.25, 700.5}, {512.0, 512.0}, {10.0, 1000.0}, {900.0, 120.0}};

template <typename Store>
void snapshot(const Store& store, std::vector<double>& out) {
  out.clear();
  auto r = store.acquire();
  ASSERT_TRUE(r);
  for (const auto& p : kProbe) {
    if constexpr (std::is_same<typename Store::Table::Px, double>::value) {
      const auto c = sf::correct_star(*r.table(), p[0], p[1]);
      out.insert(out.end(), {c.v.x, c.v.y, c.v.z, static_cast<double>(c.status)});
    } else {
      const auto c = sf::correct_star(*r.table(), sf::fixed_from_double<16>(p[0]), sf::fixed_from_double<16>(p[1]));
      out.insert(out.end(), {sf::to_double(c.v.x), sf::to_double(c.v.y), sf::to_double(c.v.z),
                             static_cast<double>(c.status)});
    }
  }
}

template <typename Store>
void flip_every_byte(sc::ScalarKind kind) {
  static Store store;
  const auto good_a = st::pack(st::default_model(1), kind);
  const auto good_b = st::pack(st::default_model(2), kind);
  ASSERT_EQ(store.load_and_activate(good_a.data(), good_a.size()), TableStatus::kOk);
  std::vector<double> before, after;
  snapshot(store, before);
  for (std::uint8_t mask : {std::uint8_t{0xFF}, std::uint8_t{0x01}, std::uint8_t{0x80}}) {
    for (std::size_t pos = 0; pos < good_b.size(); ++pos) {
      auto bad = good_b;
      bad[pos] = static_cast<std::uint8_t>(bad[pos] ^ mask);
      const TableStatus s = store.load(bad.data(), bad.size());
      ASSERT_TRUE(flip_status_ok(pos, s)) << "pos " << pos << " mask " << int(mask) << " got " << s;
      ASSERT_EQ(store.activate(), TableStatus::kNothingToActivate);
    }
  }
  snapshot(store, after);
  EXPECT_EQ(before, after);
  EXPECT_EQ(store.verify(), TableStatus::kOk);
  // Every truncation.
  for (std::size_t len = 0; len < good_b.size(); ++len) {
    const TableStatus s = store.load(good_b.data(), len);
    ASSERT_EQ(s, TableStatus::kTooShort) << len;
  }
  snapshot(store, after);
  EXPECT_EQ(before, after);
  // A good second table still loads and changes the answers; extra trailing bytes are fine.
  auto longer = good_b;
  longer.push_back(0xAB);
  ASSERT_EQ(store.load_and_activate(longer.data(), longer.size()), TableStatus::kOk);
  snapshot(store, after);
  EXPECT_NE(before, after);
}

}  // namespace

TEST(TableStore, EveryByteFlipAndTruncationRefusedF64) { flip_every_byte<StoreD>(sc::ScalarKind::kF64); }
TEST(TableStore, EveryByteFlipAndTruncationRefusedF32) { flip_every_byte<StoreD>(sc::ScalarKind::kF32); }
TEST(TableStore, EveryByteFlipAndTruncationRefusedFixed) { flip_every_byte<StoreQ>(sc::ScalarKind::kFixed); }

TEST(TableStore, ScrubCatchesRamUpsetInDecodedCoefficients) {
  static StoreD store;
  EXPECT_EQ(store.verify(), TableStatus::kNoActiveTable);
  EXPECT_FALSE(store.acquire());
  EXPECT_EQ(store.activate(), TableStatus::kNothingToActivate);
  const auto b = st::pack(st::default_model(), sc::ScalarKind::kF64);
  ASSERT_EQ(store.load_and_activate(b.data(), b.size()), TableStatus::kOk);
  EXPECT_EQ(store.verify(), TableStatus::kOk);
  auto* t = starcal::flight::TableStoreFaultInjection::active_table(store);
  ASSERT_NE(t, nullptr);
  const double saved = t->cell(17)[starcal::flight::CellWord::gy(2)];
  t->cell(17)[starcal::flight::CellWord::gy(2)] = std::nextafter(saved, 1e9);  // one-bit upset
  EXPECT_EQ(store.verify(), TableStatus::kBadCrc);
  t->cell(17)[starcal::flight::CellWord::gy(2)] = saved;
  EXPECT_EQ(store.verify(), TableStatus::kOk);
  t->node_x[3] += 1.0;
  EXPECT_EQ(store.verify(), TableStatus::kBadCrc);
  // Reload repairs it.
  ASSERT_EQ(store.load_and_activate(b.data(), b.size()), TableStatus::kOk);
  EXPECT_EQ(store.verify(), TableStatus::kOk);
}

TEST(TableStore, SecondLoadNeverOverwritesAPinnedSlot) {
  static StoreD store;
  const auto a = st::pack(st::default_model(1), sc::ScalarKind::kF64);
  const auto b = st::pack(st::default_model(2), sc::ScalarKind::kF64);
  ASSERT_EQ(store.load_and_activate(a.data(), a.size()), TableStatus::kOk);
  auto reader = store.acquire();  // pins the slot holding table A
  ASSERT_TRUE(reader);
  const auto before = sf::correct_star(*reader.table(), 400.0, 400.0);
  ASSERT_EQ(store.load_and_activate(b.data(), b.size()), TableStatus::kOk);  // goes to the other slot
  // The next load would reuse A's slot, which the reader still holds.
  EXPECT_EQ(store.load(a.data(), a.size()), TableStatus::kSlotBusy);
  EXPECT_EQ(store.activate(), TableStatus::kNothingToActivate);
  const auto still = sf::correct_star(*reader.table(), 400.0, 400.0);
  EXPECT_EQ(before.v.x, still.v.x);
  {
    auto other = store.acquire();
    ASSERT_TRUE(other);
    EXPECT_NE(other.table(), reader.table());
  }
  reader.release();
  EXPECT_EQ(store.load(a.data(), a.size()), TableStatus::kOk);
}

TEST(TableStore, ReleasedReaderLetsTheNextLoadProceed) {
  static StoreD store;
  const auto a = st::pack(st::default_model(1), sc::ScalarKind::kF64);
  ASSERT_EQ(store.load_and_activate(a.data(), a.size()), TableStatus::kOk);
  { auto r = store.acquire(); ASSERT_TRUE(r); }
  ASSERT_EQ(store.load_and_activate(a.data(), a.size()), TableStatus::kOk);
  { auto r = store.acquire(); ASSERT_TRUE(r); }
  EXPECT_EQ(store.load_and_activate(a.data(), a.size()), TableStatus::kOk);
}

TEST(Crc32, CheckValueAndByteOrder) {
  const std::uint8_t s[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(sc::crc32(s, 9), 0xCBF43926u);
  static_assert(sc::crc32(s, 0) == 0u, "empty CRC");
  std::uint8_t b[8];
  sc::put_u32(b, 0x11223344u);
  EXPECT_EQ(b[0], 0x44);
  EXPECT_EQ(b[3], 0x11);
  EXPECT_EQ(sc::get_u32(b), 0x11223344u);
  sc::put_f64(b, -1.5);
  EXPECT_EQ(b[7], 0xBF);
  EXPECT_EQ(b[6], 0xF8);
  EXPECT_EQ(sc::get_f64(b), -1.5);
  sc::put_i32(b, -2);
  EXPECT_EQ(sc::get_i32(b), -2);
  EXPECT_EQ(b[0], 0xFE);
}
