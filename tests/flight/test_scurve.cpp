// Format version 2 and the S-curve block: the writer (version 1 without a
// block, byte for byte), the block container's rules (unknown optional
// blocks skipped; unknown must-understand, duplicate, overrunning, padded
// with non-zero bytes: refused), the S-curve block's own checks, the
// runtime's S-curve step against the reference evaluation
// (common::scurve_apply), and the scrub covering it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "starcal/common/scurve_model.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/runtime_scalars.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

using Bytes = std::vector<std::uint8_t>;

template <typename S>
sf::CoefficientTable<S, 16, 16>& slot(int k) {
  static sf::CoefficientTable<S, 16, 16> t[2];
  return t[k];
}

template <typename S>
sc::TableStatus load(const Bytes& b, int k = 0) {
  return sf::decode_table(b.data(), b.size(), slot<S>(k));
}

sc::TableStatus load_all(const Bytes& b) {
  const sc::TableStatus d = load<double>(b), f = load<float>(b), q = load<sf::FixedPx>(b);
  EXPECT_EQ(d, f) << "double and float runtimes disagree";
  EXPECT_EQ(d, q) << "double and fixed runtimes disagree";
  return d;
}

/// Rewrites the version-2 table b with the given block region (bytes after
/// the version-1 body), total size and CRC.
Bytes with_region(const Bytes& b, const Bytes& region) {
  const auto g = sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx),
                                    sc::get_u16(b.data() + sc::hdr::kNy));
  Bytes out(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(g.body_end));
  out.insert(out.end(), region.begin(), region.end());
  out.resize(out.size() + 4u);
  sc::put_u16(out.data() + sc::hdr::kVersion, sc::kFormatVersionBlocks);
  sc::put_u32(out.data() + sc::hdr::kTotalSize, static_cast<std::uint32_t>(out.size()));
  st::reseal(out);
  return out;
}

/// The block region of a version-2 table.
Bytes region_of(const Bytes& b) {
  const auto g = sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx),
                                    sc::get_u16(b.data() + sc::hdr::kNy));
  return Bytes(b.begin() + static_cast<std::ptrdiff_t>(g.body_end), b.end() - 4);
}

Bytes block(std::uint16_t tag, std::uint16_t flags, const Bytes& payload, std::uint8_t pad = 0u) {
  Bytes out(8u + sc::block_padded_length(payload.size()), pad);
  sc::put_u16(out.data(), tag);
  sc::put_u16(out.data() + 2, flags);
  sc::put_u32(out.data() + 4, static_cast<std::uint32_t>(payload.size()));
  if (!payload.empty()) std::memcpy(out.data() + 8, payload.data(), payload.size());  // memcpy from null is undefined
  return out;
}

Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST(TableVersion2, WithoutScurveTheWriterEmitsVersionOne) {
  const auto m = st::default_model();
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const Bytes b = st::pack(m, kind);
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(sc::get_u16(b.data() + sc::hdr::kVersion), sc::kFormatVersionPlain);
    EXPECT_EQ(b.size(), sc::encoded_table_size(kind, m.nx, m.ny));
  }
}

TEST(TableVersion2, ScurveTableIsTheVersionOneBodyPlusOneBlock) {
  const auto m = st::default_scurve_model();
  auto plain = m;
  plain.has_scurve = false;
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const Bytes b = st::pack(m, kind), p = st::pack(plain, kind);
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(sc::get_u16(b.data() + sc::hdr::kVersion), sc::kFormatVersionBlocks);
    const std::size_t body = p.size() - 4u;
    ASSERT_GT(b.size(), body);
    // Same body but for the version and total size fields.
    for (std::size_t k = 0; k < body; ++k) {
      if (k >= sc::hdr::kVersion && k < sc::hdr::kVersion + 2u) continue;
      if (k >= sc::hdr::kTotalSize && k < sc::hdr::kTotalSize + 4u) continue;
      ASSERT_EQ(b[k], p[k]) << "byte " << k;
    }
    sc::BlockList list;
    ASSERT_EQ(sc::parse_table_blocks(b.data(), body, b.size() - 4u, list), sc::TableStatus::kOk);
    ASSERT_EQ(list.count, 1u);
    EXPECT_EQ(list.blocks[0].tag, static_cast<std::uint16_t>(sc::BlockTag::kScurve));
    EXPECT_EQ(list.blocks[0].flags, sc::kBlockMustUnderstand);
    EXPECT_EQ(list.blocks[0].length, sc::scurve_payload_size(sc::scalar_width(b[sc::hdr::kKind]), 12));
    EXPECT_EQ(load_all(b), sc::TableStatus::kOk);
    EXPECT_EQ(slot<double>(0).scurve.bins, 12);
    EXPECT_EQ(slot<sf::FixedPx>(0).scurve.bins, 12);
  }
}

TEST(TableVersion2, VersionOneTablesLoadWithoutScurve) {
  const Bytes b = st::pack(st::default_scurve_model(), sc::ScalarKind::kF64);
  ASSERT_EQ(load<double>(b), sc::TableStatus::kOk);
  ASSERT_EQ(slot<double>(0).scurve.bins, 12);
  // The same slot, reloaded with a version-1 table: no S-curve left behind.
  ASSERT_EQ(load<double>(st::pack(st::default_model(), sc::ScalarKind::kF64)), sc::TableStatus::kOk);
  EXPECT_EQ(slot<double>(0).scurve.bins, 0);
}

TEST(TableVersion2, UnknownOptionalBlockIsSkipped) {
  const Bytes b = st::pack(st::default_scurve_model(), sc::ScalarKind::kF64);
  const Bytes extra = block(0x7001u, 0u, Bytes{1, 2, 3, 4, 5});
  for (const Bytes& region : {cat(extra, region_of(b)), cat(region_of(b), extra)}) {
    const Bytes t = with_region(b, region);
    ASSERT_EQ(load_all(t), sc::TableStatus::kOk);
    ASSERT_EQ(load<double>(b, 1), sc::TableStatus::kOk);
    const auto r0 = sf::correct_star(slot<double>(0), 300.3, 700.7);
    const auto r1 = sf::correct_star(slot<double>(1), 300.3, 700.7);
    EXPECT_EQ(r0.x_px, r1.x_px);
    EXPECT_EQ(r0.v.x, r1.v.x);
  }
  // Only an unknown optional block: loads, without an S-curve.
  ASSERT_EQ(load_all(with_region(b, extra)), sc::TableStatus::kOk);
  EXPECT_EQ(slot<double>(0).scurve.bins, 0);
}

TEST(TableVersion2, ContainerRefusals) {
  const Bytes b = st::pack(st::default_scurve_model(), sc::ScalarKind::kF64);
  const Bytes s = region_of(b);
  EXPECT_EQ(load_all(with_region(b, cat(s, block(0x7001u, sc::kBlockMustUnderstand, Bytes{9})))),
            sc::TableStatus::kUnknownBlock);
  EXPECT_EQ(load_all(with_region(b, cat(s, s))), sc::TableStatus::kBadBlock);             // duplicate
  EXPECT_EQ(load_all(with_region(b, cat(s, block(0u, 0u, Bytes{1})))), sc::TableStatus::kBadBlock);  // tag 0
  EXPECT_EQ(load_all(with_region(b, cat(s, block(0x7001u, 0x0002u, Bytes{1})))), sc::TableStatus::kReservedNonZero);
  EXPECT_EQ(load_all(with_region(b, cat(s, block(0x7001u, 0u, Bytes{1}, 0xAAu)))), sc::TableStatus::kReservedNonZero);
  Bytes over = block(0x7001u, 0u, Bytes{1, 2, 3, 4});
  sc::put_u32(over.data() + 4, 4096u);  // payload length beyond the region
  EXPECT_EQ(load_all(with_region(b, cat(s, over))), sc::TableStatus::kBadBlock);
  Bytes half(s.begin(), s.begin() + 4);  // a truncated block header
  half.resize(4);
  EXPECT_EQ(load_all(with_region(b, cat(s, half))), sc::TableStatus::kBadBlock);
  // A version-2 table without any block: refused by the size rule.
  EXPECT_EQ(load_all(with_region(b, Bytes{})), sc::TableStatus::kSizeMismatch);
  // Too many blocks.
  Bytes many = s;
  for (std::uint16_t k = 0; k < sc::kMaxTableBlocks; ++k) many = cat(many, block(static_cast<std::uint16_t>(0x7001u + k), 0u, Bytes{}));
  EXPECT_EQ(load_all(with_region(b, many)), sc::TableStatus::kBadBlock);
  // A version-1 table whose size covers extra bytes is still refused.
  Bytes v1 = st::pack(st::default_model(), sc::ScalarKind::kF64);
  v1.insert(v1.end() - 4, 8u, 0u);
  sc::put_u32(v1.data() + sc::hdr::kTotalSize, static_cast<std::uint32_t>(v1.size()));
  sc::put_u32(v1.data() + v1.size() - 4u, sc::crc32(v1.data(), v1.size() - 4u));
  EXPECT_EQ(load_all(v1), sc::TableStatus::kSizeMismatch);
}

namespace {

/// The S-curve table of model m in kind with its block payload patched by f.
template <typename F>
Bytes patched(const st::SyntheticModel& m, sc::ScalarKind kind, F f) {
  const Bytes b = st::pack(m, kind);
  Bytes region = region_of(b);
  Bytes payload(region.begin() + 8, region.begin() + 8 + static_cast<std::ptrdiff_t>(sc::get_u32(region.data() + 4)));
  f(payload);
  return with_region(b, block(sc::get_u16(region.data()), sc::get_u16(region.data() + 2), payload));
}

}  // namespace

TEST(TableVersion2, ScurveBlockRefusals) {
  const auto m = st::default_scurve_model();
  const auto K = sc::ScalarKind::kF64;
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { p.pop_back(); })), sc::TableStatus::kBadBlock);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_u16(p.data(), 3u); })), sc::TableStatus::kBadBlock);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_u16(p.data(), 65u); })), sc::TableStatus::kBadBlock);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_u16(p.data(), 11u); })), sc::TableStatus::kBadBlock);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { p[sc::scb::kQBase] = 1u; })), sc::TableStatus::kReservedNonZero);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { p[sc::scb::kReserved] = 1u; })), sc::TableStatus::kReservedNonZero);
  const std::size_t x_base0 = sc::scb::kScalars + 8u * sc::scb::kTables;
  EXPECT_EQ(load_all(patched(m, K, [&](Bytes& p) { sc::put_f64(p.data() + x_base0, std::nan("")); })),
            sc::TableStatus::kNonFinite);
  // A correction that could exceed a pixel: |base| + |slope|·max rho2 > 1
  // (every x base set alike, so that the phase slope stays that of the
  // slopes; the largest slope about 0.027 px, max rho2 about 1.02: 0.99
  // fails, 0.95 passes).
  auto every_x_base = [&](double v) {
    return [v](Bytes& p) {  // x_base0: a constant, not captured
      for (std::size_t k = 0; k < 12u; ++k) sc::put_f64(p.data() + x_base0 + 8u * k, v);
    };
  };
  EXPECT_EQ(load_all(patched(m, K, every_x_base(0.99))), sc::TableStatus::kOutOfRange);
  EXPECT_EQ(load_all(patched(m, K, every_x_base(0.95))), sc::TableStatus::kOk);
  const std::size_t x_base3 = x_base0 + 8u * 3u;
  EXPECT_EQ(load_all(patched(m, K, [&](Bytes& p) { sc::put_f64(p.data() + x_base3, 0.95); })), sc::TableStatus::kOk);
  // Centre far outside the detector; a radius so small that rho2 explodes.
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_f64(p.data() + sc::scb::kScalars, 5000.0); })),
            sc::TableStatus::kOutOfRange);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_f64(p.data() + sc::scb::kScalars + 16u, 1e-3); })),
            sc::TableStatus::kOutOfRange);
  EXPECT_EQ(load_all(patched(m, K, [](Bytes& p) { sc::put_f64(p.data() + sc::scb::kScalars + 16u, 1e-13); })),
            sc::TableStatus::kOutOfRange);
}

TEST(TableVersion2, EncoderRefusesBadBins) {
  auto m = st::default_scurve_model();
  m.scurve.bins = 3;
  EXPECT_TRUE(st::pack(m, sc::ScalarKind::kF64).empty());
  m.scurve.bins = 65;
  EXPECT_TRUE(st::pack(m, sc::ScalarKind::kF64).empty());
}

namespace {

/// The S-curve step of runtime S against the reference evaluation: the
/// corrected centroid of the S-curve table at (x, y) equals the plain
/// table's at scurve_apply(x, y). Returns the largest |difference| in px.
template <typename S>
double scurve_step_error(sc::ScalarKind kind, int stars, double* largest_correction) {
  // Zero cell terms for float and fixed point (see without_cell_terms): the
  // two lookups' inputs differ by one rounding there.
  const auto m = std::is_same<S, double>::value ? st::default_scurve_model(3)
                                                : st::without_cell_terms(st::default_scurve_model(3));
  auto plain = m;
  plain.has_scurve = false;
  EXPECT_EQ(load<S>(st::pack(m, kind), 0), sc::TableStatus::kOk);
  EXPECT_EQ(load<S>(st::pack(plain, kind), 1), sc::TableStatus::kOk);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-0.5, m.width - 0.5), uy(-0.5, m.height - 0.5);
  double worst = 0.0, corr = 0.0;
  for (int k = 0; k < stars; ++k) {
    // Include centroids just below and at integers (the phase's wrap).
    double x = ux(rng), y = uy(rng);
    if (k % 7 == 0) x = std::floor(x) + (k % 2 == 0 ? 0.0 : -1e-12);
    if (k % 11 == 0) y = std::floor(y) - 1e-9;
    if (!(x >= -0.5 && x < m.width - 0.5 && y >= -0.5 && y < m.height - 0.5)) continue;
    const S xs = st::to_scalar<S>(x), ys = st::to_scalar<S>(y);
    double xd = 0, yd = 0;
    if constexpr (std::is_same<S, sf::FixedPx>::value) {
      xd = sf::to_double(xs);
      yd = sf::to_double(ys);
    } else {
      xd = static_cast<double>(xs);
      yd = static_cast<double>(ys);
    }
    double xc = 0, yc = 0;
    sc::scurve_apply(m.scurve, xd, yd, xc, yc);
    corr = std::fmax(corr, std::fmax(std::fabs(xc - xd), std::fabs(yc - yd)));
    const auto r = sf::correct_star(slot<S>(0), xs, ys);
    const auto p = sf::correct_star(slot<S>(1), st::to_scalar<S>(xc), st::to_scalar<S>(yc));
    EXPECT_EQ(r.status, p.status) << x << ", " << y;
    double e = 0;
    if constexpr (std::is_same<S, sf::FixedPx>::value) {
      e = std::fmax(std::fabs(sf::to_double(r.x_px) - sf::to_double(p.x_px)),
                    std::fabs(sf::to_double(r.y_px) - sf::to_double(p.y_px)));
    } else {
      e = std::fmax(std::fabs(double(r.x_px) - double(p.x_px)), std::fabs(double(r.y_px) - double(p.y_px)));
    }
    worst = std::fmax(worst, e);
  }
  *largest_correction = corr;
  return worst;
}

}  // namespace

TEST(ScurveStep, DoubleMatchesTheReferenceEvaluation) {
  double corr = 0;
  const double e = scurve_step_error<double>(sc::ScalarKind::kF64, 200000, &corr);
  std::printf("  double: largest S-curve correction %.4f px, largest difference %.2e px\n", corr, e);
  EXPECT_GT(corr, 0.04);  // the S-curve is there
  EXPECT_LE(e, 1e-9);
}

TEST(ScurveStep, FloatAndFixedMatchTheReferenceEvaluation) {
  double corr = 0;
  const double ef = scurve_step_error<float>(sc::ScalarKind::kF32, 100000, &corr);
  const double eq = scurve_step_error<sf::FixedPx>(sc::ScalarKind::kFixed, 100000, &corr);
  std::printf("  float %.2e px, fixed %.2e px\n", ef, eq);
  // One input rounding of the corrected point (float: 6e-5 px at 1000 px;
  // fixed: 1.5e-5 px) amplified by the correction's gradient, plus the step's own rounding.
  EXPECT_LE(ef, 3e-4);
  EXPECT_LE(eq, 1e-4);
}

TEST(ScurveStep, OffDetectorAndNonFiniteStarsAreNotCorrected) {
  const auto m = st::default_scurve_model();
  auto plain = m;
  plain.has_scurve = false;
  ASSERT_EQ(load<double>(st::pack(m, sc::ScalarKind::kF64), 0), sc::TableStatus::kOk);
  ASSERT_EQ(load<double>(st::pack(plain, sc::ScalarKind::kF64), 1), sc::TableStatus::kOk);
  const double inf = std::numeric_limits<double>::infinity();
  const double pts[][2] = {{-0.75, 500.25}, {1024.25, 10.3}, {1e30, -1e30}, {std::nan(""), 3.0}, {inf, 5.0}};
  for (const auto& p : pts) {
    const auto r = sf::correct_star(slot<double>(0), p[0], p[1]);
    const auto q = sf::correct_star(slot<double>(1), p[0], p[1]);
    EXPECT_EQ(r.status, q.status);
    EXPECT_TRUE((std::isnan(r.x_px) && std::isnan(q.x_px)) || r.x_px == q.x_px);
    EXPECT_TRUE((std::isnan(r.v.z) && std::isnan(q.v.z)) || r.v.z == q.v.z);
  }
}

TEST(ScurveStep, ScrubCoversTheScurve) {
  ASSERT_EQ(load<double>(st::pack(st::default_scurve_model(), sc::ScalarKind::kF64)), sc::TableStatus::kOk);
  auto& t = slot<double>(0);
  const sf::ScrubSum c0 = sf::decoded_checksum(t);
  t.scurve.xb1[3] = std::nextafter(t.scurve.xb1[3], 1.0);
  EXPECT_NE(sf::decoded_checksum(t), c0);
  ASSERT_EQ(load<sf::FixedPx>(st::pack(st::default_scurve_model(), sc::ScalarKind::kFixed)), sc::TableStatus::kOk);
  auto& q = slot<sf::FixedPx>(0);
  const sf::ScrubSum q0 = sf::decoded_checksum(q);
  q.scurve.y_slope[q.scurve.bins] ^= 1;  // the repeated entry is covered too
  EXPECT_NE(sf::decoded_checksum(q), q0);
}
