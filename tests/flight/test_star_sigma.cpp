// The star-weight block and the σ returned with each star: the block
// round-trips (every runtime returns exactly the σ written for the star's
// cell, the star itself bit-identical to correct_star), a table without it
// returns no σ and the flag, a runtime that does not know the tag ignores the
// block, a damaged or absurd block is refused with a status by every runtime,
// the encoder refuses values the block cannot hold, and the scrub covers σ.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_sigma_block.hpp"
#include "starcal/common/table_sigma_encoder.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/runtime_scalars.hpp"
#include "support/synthetic_table.hpp"
#include "support/table_seal.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr auto kKinds = {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed};

template <typename S>
sf::CoefficientTable<S, 16, 16>& slot() {
  static sf::CoefficientTable<S, 16, 16> t;
  return t;
}

template <typename S>
sc::TableStatus load(const Bytes& b) {
  return sf::decode_table(b.data(), b.size(), slot<S>());
}

sc::TableStatus load_all(const Bytes& b) {
  const sc::TableStatus d = load<double>(b), f = load<float>(b), q = load<sf::FixedPx>(b);
  EXPECT_EQ(d, f) << "double and float runtimes disagree";
  EXPECT_EQ(d, q) << "double and fixed runtimes disagree";
  return d;
}

/// A σ per cell that differs from cell to cell (arcsec, exact in 2^-8).
std::vector<double> sigma_of_cells(std::size_t cells, double base, double step) {
  std::vector<double> s(cells);
  for (std::size_t c = 0; c < cells; ++c) s[c] = base + step * static_cast<double>(c % 37u);
  return s;
}

struct SigmaTable {
  Bytes bytes;
  std::vector<double> sx, sy;
};

SigmaTable with_sigma(const st::SyntheticModel& m, sc::ScalarKind kind) {
  SigmaTable t;
  t.bytes = st::pack(m, kind);
  const std::size_t cells = static_cast<std::size_t>(m.nx - 1) * static_cast<std::size_t>(m.ny - 1);
  t.sx = sigma_of_cells(cells, 1.5, 0.25);
  t.sy = sigma_of_cells(cells, 2.0, 0.125);
  std::size_t size = t.bytes.size();
  t.bytes.resize(size + sc::sigma_block_size(cells));
  EXPECT_EQ(sc::append_sigma_block(t.bytes.data(), size, t.bytes.size(), t.sx.data(), t.sy.data()),
            sc::EncodeError::kNone);
  t.bytes.resize(size);
  return t;
}

/// The payload of the table's star-weight block, edited by f, then resealed.
template <typename F>
Bytes patched(Bytes b, F f) {
  const auto g = sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx),
                                    sc::get_u16(b.data() + sc::hdr::kNy));
  sc::BlockList list;
  EXPECT_EQ(sc::parse_table_blocks(b.data(), g.body_end, b.size() - 4u, list), sc::TableStatus::kOk);
  const sc::BlockRef* r = list.find(sc::BlockTag::kStarSigma);
  EXPECT_NE(r, nullptr);
  if (r == nullptr) return b;
  f(b.data() + r->payload_offset - sc::kBlockHeaderSize, b.data() + r->payload_offset);
  st::reseal(b);
  return b;
}

template <typename S>
double sigma_arcsec(typename sf::SigmaRepr<S>::Type v) {
  if constexpr (sf::SigmaRepr<S>::kFixed) {
    return static_cast<double>(v) / 65536.0;
  } else {
    return static_cast<double>(v);
  }
}

/// Every star of a random sample: the weighted call's star equals
/// correct_star's bit for bit, and its σ is the one written for its cell.
template <typename S>
void expect_round_trip(const st::SyntheticModel& m, const SigmaTable& t) {
  ASSERT_EQ(load<S>(t.bytes), sc::TableStatus::kOk);
  const auto& tab = slot<S>();
  ASSERT_EQ(tab.sigma.cells, (m.nx - 1) * (m.ny - 1));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0.0, m.width - 1.0), uy(0.0, m.height - 1.0);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const double x = ux(rng), y = uy(rng);
    int count = 0;
    const int ci = st::exact_cell(m, x, y, &count);
    if (ci < 0 || count != 1) continue;  // on an edge or outside the mesh: the cell is a tie-break
    const auto plain = sf::correct_star(tab, st::to_scalar<S>(x), st::to_scalar<S>(y));
    const auto w = sf::correct_star_weighted(tab, st::to_scalar<S>(x), st::to_scalar<S>(y));
    ASSERT_EQ(std::memcmp(&plain.v, &w.star.v, sizeof plain.v), 0) << "star differs at " << x << ", " << y;
    ASSERT_EQ(plain.status, w.star.status);
    ASSERT_TRUE(w.has_sigma);
    ASSERT_EQ(sigma_arcsec<S>(w.sigma_x), t.sx[static_cast<std::size_t>(ci)]) << "cell " << ci;
    ASSERT_EQ(sigma_arcsec<S>(w.sigma_y), t.sy[static_cast<std::size_t>(ci)]) << "cell " << ci;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(StarSigma, BlockRoundTripsInEveryRuntime) {
  const st::SyntheticModel m = st::default_model(3);
  for (const sc::ScalarKind kind : kKinds) {
    const SigmaTable t = with_sigma(m, kind);
    EXPECT_EQ(sc::get_u16(t.bytes.data() + sc::hdr::kVersion), sc::kFormatVersionBlocks);
    expect_round_trip<double>(m, t);
    expect_round_trip<float>(m, t);
    expect_round_trip<sf::FixedPx>(m, t);
  }
}

template <typename S>
void expect_no_sigma(const Bytes& b) {
  ASSERT_EQ(load<S>(b), sc::TableStatus::kOk);
  const auto& tab = slot<S>();
  EXPECT_EQ(tab.sigma.cells, 0);
  const auto w = sf::correct_star_weighted(tab, st::to_scalar<S>(100.25), st::to_scalar<S>(200.5));
  const auto plain = sf::correct_star(tab, st::to_scalar<S>(100.25), st::to_scalar<S>(200.5));
  EXPECT_FALSE(w.has_sigma);
  EXPECT_EQ(sigma_arcsec<S>(w.sigma_x), 0.0);
  EXPECT_EQ(sigma_arcsec<S>(w.sigma_y), 0.0);
  EXPECT_EQ(std::memcmp(&plain.v, &w.star.v, sizeof plain.v), 0);
  EXPECT_EQ(plain.status, w.star.status);
}

TEST(StarSigma, TableWithoutBlockReturnsNoSigma) {
  const st::SyntheticModel m = st::default_model(4);
  for (const sc::ScalarKind kind : kKinds) {
    const Bytes b = st::pack(m, kind);
    expect_no_sigma<double>(b);
    expect_no_sigma<float>(b);
    expect_no_sigma<sf::FixedPx>(b);
  }
}

TEST(StarSigma, UnknownOptionalTagIsIgnored) {
  // What a runtime that predates the block sees: an optional block of a tag
  // it does not know. Here the tag is renumbered to one no runtime knows.
  const st::SyntheticModel m = st::default_model(5);
  const Bytes b = patched(with_sigma(m, sc::ScalarKind::kF64).bytes,
                          [](std::uint8_t* head, std::uint8_t*) { sc::put_u16(head + sc::blk::kTag, 0x7F01u); });
  expect_no_sigma<double>(b);
  expect_no_sigma<sf::FixedPx>(b);
}

TEST(StarSigma, NonFiniteCentroidHasNoSigma) {
  const st::SyntheticModel m = st::default_model(6);
  const SigmaTable t = with_sigma(m, sc::ScalarKind::kF32);
  ASSERT_EQ(load<double>(t.bytes), sc::TableStatus::kOk);
  const auto w = sf::correct_star_weighted(slot<double>(), std::numeric_limits<double>::quiet_NaN(), 10.0);
  EXPECT_EQ(w.star.status, sc::kStarNonFinite);
  EXPECT_FALSE(w.has_sigma);
  EXPECT_EQ(w.sigma_x, 0.0);
}

TEST(StarSigma, DamagedBlockIsRefusedByEveryRuntime) {
  const st::SyntheticModel m = st::default_model(7);
  const Bytes good = with_sigma(m, sc::ScalarKind::kFixed).bytes;
  ASSERT_EQ(load_all(good), sc::TableStatus::kOk);
  // One cell too few in the count.
  EXPECT_EQ(load_all(patched(good, [](std::uint8_t*, std::uint8_t* p) {
              sc::put_u32(p + sc::sigma_blk::kCells, sc::get_u32(p + sc::sigma_blk::kCells) - 1u);
            })),
            sc::TableStatus::kBadBlock);
  // A payload length that is not 8 + 4·cells: 4 bytes short, the last σ pair
  // is then read as the start of another block that does not fit.
  EXPECT_EQ(load_all(patched(good, [](std::uint8_t* h, std::uint8_t*) {
              sc::put_u32(h + sc::blk::kLength, sc::get_u32(h + sc::blk::kLength) - 4u);
            })),
            sc::TableStatus::kBadBlock);
  EXPECT_EQ(load_all(patched(good, [](std::uint8_t*, std::uint8_t* p) { p[sc::sigma_blk::kReserved + 2] = 1u; })),
            sc::TableStatus::kReservedNonZero);
  // A σ of 0: no estimate, an infinite weight.
  EXPECT_EQ(load_all(patched(good, [](std::uint8_t*, std::uint8_t* p) {
              sc::put_u16(p + sc::sigma_blk::kValues + 4u * 17u + 2u, 0u);
            })),
            sc::TableStatus::kOutOfRange);
  // Marked "must understand" stays loadable (the runtime knows it); an
  // unknown flag bit is refused by the container.
  EXPECT_EQ(load_all(patched(good, [](std::uint8_t* h, std::uint8_t*) { sc::put_u16(h + sc::blk::kFlags, 0x0002u); })),
            sc::TableStatus::kReservedNonZero);
  // A flipped byte without a reseal: the CRC.
  Bytes flipped = good;
  flipped[flipped.size() - 12u] ^= 0x10u;
  EXPECT_EQ(load_all(flipped), sc::TableStatus::kBadCrc);
}

TEST(StarSigma, EncoderRefusesWhatTheBlockCannotHold) {
  const st::SyntheticModel m = st::default_model(8);
  Bytes b = st::pack(m, sc::ScalarKind::kF64);
  const Bytes before = b;
  const std::size_t cells = static_cast<std::size_t>(m.nx - 1) * static_cast<std::size_t>(m.ny - 1);
  std::vector<double> sx(cells, 3.0), sy(cells, 3.0);
  std::size_t size = b.size();
  b.resize(size + sc::sigma_block_size(cells));
  sx[4] = 256.0;  // beyond the u16 at 2^-8 arcsec
  EXPECT_EQ(sc::append_sigma_block(b.data(), size, b.size(), sx.data(), sy.data()), sc::EncodeError::kBadBlock);
  sx[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sc::append_sigma_block(b.data(), size, b.size(), sx.data(), sy.data()), sc::EncodeError::kNonFinite);
  sx[4] = -1.0;
  EXPECT_EQ(sc::append_sigma_block(b.data(), size, b.size(), sx.data(), sy.data()), sc::EncodeError::kBadBlock);
  EXPECT_EQ(size, before.size());
  EXPECT_TRUE(std::equal(before.begin(), before.end(), b.begin())) << "a refused block changed the table";
  // A σ below half a unit is stored as one unit, never 0.
  sx[4] = 1e-6;
  EXPECT_EQ(sc::append_sigma_block(b.data(), size, b.size(), sx.data(), sy.data()), sc::EncodeError::kNone);
  ASSERT_EQ(load<double>(b), sc::TableStatus::kOk);
  EXPECT_EQ(slot<double>().sigma.xy[8], 1.0 / 256.0);
}

TEST(StarSigma, ScrubCoversSigma) {
  const st::SyntheticModel m = st::default_model(9);
  const SigmaTable t = with_sigma(m, sc::ScalarKind::kF64);
  ASSERT_EQ(load<float>(t.bytes), sc::TableStatus::kOk);
  auto& tab = slot<float>();
  const sf::ScrubSum before = sf::decoded_checksum(tab);
  tab.sigma.xy[5] += 1.0f;
  EXPECT_NE(sf::decoded_checksum(tab), before);
  tab.sigma.xy[5] -= 1.0f;
  EXPECT_EQ(sf::decoded_checksum(tab), before);
}

}  // namespace
