// decode_table() of every stored kind into every runtime scalar, and the
// three runtimes agreeing on one star.
#include <gtest/gtest.h>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
using starcal::testing::default_model;
using starcal::testing::pack;

TEST(Smoke, DecodesEveryKindIntoEveryScalar) {
  const auto m = default_model();
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto bytes = pack(m, kind);
    ASSERT_FALSE(bytes.empty());
    static sf::CoefficientTable<double, 16, 16> td;
    static sf::CoefficientTable<float, 16, 16> tf;
    static sf::CoefficientTable<sf::FixedPx, 16, 16> tq;
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), td), sc::TableStatus::kOk) << int(kind);
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), tf), sc::TableStatus::kOk) << int(kind);
    EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), tq), sc::TableStatus::kOk) << int(kind);
    const auto rd = sf::correct_star(td, 300.25, 700.5);
    const auto rf = sf::correct_star(tf, 300.25f, 700.5f);
    const auto rq = sf::correct_star(tq, sf::fixed_from_double<16>(300.25), sf::fixed_from_double<16>(700.5));
    EXPECT_NEAR(rd.x_px, rf.x_px, 1e-3);
    EXPECT_NEAR(rd.x_px, sf::to_double(rq.x_px), 1e-3);
    EXPECT_NEAR(rd.v.x, sf::to_double(rq.v.x), 1e-7);
  }
}
