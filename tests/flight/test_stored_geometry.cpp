// The stored-geometry checks (stored_geometry.hpp): the one pass over the
// nodes gives, on every table, the status the three passes it replaced gave
// (support/reference_stored_geometry.hpp), first failure included, over
// tables made to fail each check and several at once: nodes moved out of
// range, cells folded, the index guess made to miss, cells disabled, in
// every stored kind.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "starcal/common/table_header.hpp"
#include "starcal/flight/stored_geometry.hpp"
#include "support/reference_stored_geometry.hpp"
#include "support/synthetic_table.hpp"

namespace {

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

// A model with some of its nodes, flags and index guess disturbed.
st::SyntheticModel disturbed(std::mt19937_64& rng, int trial) {
  st::MeshShape shape;
  shape.jitter = (trial % 3) * 2.0;
  st::SyntheticModel m = st::make_model(static_cast<std::uint16_t>(4 + trial % 9), static_cast<std::uint16_t>(3 + trial % 7),
                                        shape, static_cast<std::uint32_t>(trial + 1));
  std::uniform_int_distribution<std::size_t> node(0, m.node_x.size() - 1);
  std::uniform_int_distribution<int> what(0, 7);
  std::normal_distribution<double> move(0.0, 60.0);
  const int changes = 1 + trial % 3;
  for (int c = 0; c < changes; ++c) {
    const std::size_t k = node(rng);
    switch (what(rng)) {
      case 0: m.node_x[k] += move(rng); break;                    // may fold a cell
      case 1: m.node_y[k] += move(rng) * 3.0; break;
      case 2: m.node_x[k] = -0.5 * m.width - 1.0 - (trial % 5); break;  // out of range
      case 3: m.node_y[k] = 1.5 * m.height + 0.5; break;
      case 4: m.guess[trial % 4] *= 4.0; break;                   // the guess misses
      case 5: m.guess[4 + trial % 2] += 300.0; break;
      case 6: m.flags[k % m.cells()] = sc::kCellDisabled; break;
      default: std::swap(m.node_x[k], m.node_x[(k + 1) % m.node_x.size()]); break;
    }
  }
  return m;
}

TEST(StoredGeometry, OnePassGivesTheStatusOfTheThreePassesOnEveryTable) {
  std::mt19937_64 rng(23u);
  int compared = 0, ok = 0, folded = 0, range = 0, unbounded = 0;
  const sc::ScalarKind kinds[3] = {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed};
  for (int trial = 0; trial < 1500; ++trial) {
    const st::SyntheticModel m = disturbed(rng, trial);
    const std::vector<std::uint8_t> bytes = st::pack_beyond_limits(m, kinds[trial % 3]);
    if (bytes.empty()) continue;
    sc::TableHeader h;
    if (sc::parse_table_header(bytes.data(), bytes.size(), h) != sc::TableStatus::kOk) continue;
    const sc::TableStatus got = sf::detail::check_stored_geometry(bytes.data(), h);
    const sc::TableStatus want = sf::reference_geometry::check_stored_geometry(bytes.data(), h);
    ASSERT_EQ(got, want) << "trial " << trial;
    ++compared;
    ok += got == sc::TableStatus::kOk ? 1 : 0;
    folded += got == sc::TableStatus::kBadMesh ? 1 : 0;
    range += got == sc::TableStatus::kOutOfRange ? 1 : 0;
    unbounded += got == sc::TableStatus::kLookupUnbounded ? 1 : 0;
  }
  EXPECT_GT(compared, 1200);
  // Every status is reached often enough to compare the ranking.
  EXPECT_GT(ok, 50);
  EXPECT_GT(folded, 50);
  EXPECT_GT(range, 50);
  EXPECT_GT(unbounded, 20);
  std::printf("compared %d: ok %d, kBadMesh %d, kOutOfRange %d, kLookupUnbounded %d\n", compared, ok, folded, range,
              unbounded);
}

}  // namespace
