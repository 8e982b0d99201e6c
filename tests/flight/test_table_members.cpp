// The one list of the decoded table's members (for_each_member in
// coefficient_table.hpp, and the lists of the structs it holds) against the
// objects themselves: every direct member listed once, in declaration order,
// the listed extents (at capacity) spanning the whole object with nothing but
// padding between them. A member added to a struct but not to its list fails
// here instead of falling silently outside the RAM scrub (decoded_checksum); the
// scrub itself is checked to see every byte the list says is in use.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "starcal/flight/runtime.hpp"
#include "support/synthetic_table.hpp"

namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace st = starcal::testing;

namespace {

// The number of direct members of an aggregate: T{{a}, {a}, ...} with one
// braced initializer per member compiles for at most as many initializers as
// T has members (an array or a struct member takes one braced initializer,
// never more: braced lists are not elided).
struct AnyInit {
  template <typename U>
  constexpr operator U() const noexcept;  // declared only: used unevaluated
};

template <typename T, typename Seq, typename = void>
struct InitialisableWith : std::false_type {};
template <typename T, std::size_t... I>
struct InitialisableWith<T, std::index_sequence<I...>, std::void_t<decltype(T{{((void)I, AnyInit{})}...})>>
    : std::true_type {};

template <typename T, std::size_t N = 0>
constexpr std::size_t direct_members() {
  static_assert(std::is_aggregate<T>::value, "counts the members of an aggregate");
  if constexpr (InitialisableWith<T, std::make_index_sequence<N + 1>>::value) {
    return direct_members<T, N + 1>();
  } else {
    return N;
  }
}

template <typename Object>
std::string list_mismatch(const Object& o);

/// A for_each_member visitor that records each member's extent at capacity,
/// and checks the list of each member that is a struct in turn.
struct Extent {
  std::size_t offset, size, align;
};
struct LayoutProbe {
  const unsigned char* base;
  std::vector<Extent> seen;
  bool used_within_capacity = true;
  std::string nested;  // what is wrong in a struct member's own list
  template <typename T>
  void operator()(const T* first, std::size_t used, std::size_t capacity) {
    used_within_capacity = used_within_capacity && used <= capacity;
    seen.push_back({offset_of(first), sizeof(T) * capacity, alignof(T)});
  }
  template <typename T>
  void operator()(const T& member) {
    seen.push_back({offset_of(&member), sizeof(T), alignof(T)});
    if constexpr (!std::is_arithmetic<T>::value && !std::is_enum<T>::value) {
      const std::string m = list_mismatch(member);
      if (!m.empty() && nested.empty()) nested = "in member " + std::to_string(seen.size() - 1) + ": " + m;
    }
  }
  std::size_t offset_of(const void* p) const {
    return static_cast<std::size_t>(static_cast<const unsigned char*>(p) - base);
  }
};

/// Empty when `o`'s list covers it exactly; otherwise what is wrong.
template <typename Object>
std::string list_mismatch(const Object& o) {
  LayoutProbe p{reinterpret_cast<const unsigned char*>(&o), {}, true, {}};
  for_each_member(o, p);
  if (!p.nested.empty()) return p.nested;
  const std::size_t declared = direct_members<Object>();
  if (p.seen.size() != declared) {
    return std::to_string(p.seen.size()) + " members listed, " + std::to_string(declared) + " declared";
  }
  if (!p.used_within_capacity) return "a used count above its capacity";
  if (p.seen.empty() || p.seen[0].offset != 0u) return "the first member listed is not the first declared";
  for (std::size_t k = 0; k + 1 < p.seen.size(); ++k) {
    const std::size_t end = p.seen[k].offset + p.seen[k].size;
    const Extent& next = p.seen[k + 1];
    // Padding before a member is always shorter than its alignment: a
    // longer gap holds a member the list leaves out.
    if (end > next.offset || next.offset - end >= next.align) {
      return "member " + std::to_string(k + 1) + " listed at offset " + std::to_string(next.offset) +
             ", previous one ends at " + std::to_string(end);
    }
  }
  const std::size_t end = p.seen.back().offset + p.seen.back().size;
  if (end > sizeof(Object) || sizeof(Object) - end >= alignof(Object)) {
    return "the last member listed ends at " + std::to_string(end) + " of " + std::to_string(sizeof(Object));
  }
  return {};
}

template <typename Table>
void expect_table_listed(const char* what) {
  static Table t;  // large: static storage
  EXPECT_EQ(list_mismatch(t), "") << what;  // and the lists of its struct members
}

}  // namespace

TEST(TableMembers, EveryMemberOfEveryTableIsListedInDeclarationOrder) {
  expect_table_listed<sf::CoefficientTable<double, 2, 2>>("double 2x2");
  expect_table_listed<sf::CoefficientTable<double, 12, 9>>("double 12x9");
  expect_table_listed<sf::CoefficientTable<float, 2, 2>>("float 2x2");
  expect_table_listed<sf::CoefficientTable<float, 12, 9>>("float 12x9");
  expect_table_listed<sf::CoefficientTable<sf::FixedPx, 2, 2>>("fixed 2x2");
  expect_table_listed<sf::CoefficientTable<sf::FixedPx, 12, 9>>("fixed 12x9");
}

// The check itself: a struct with one member left out of its list, once
// where it leaves a gap and once where it hides in padding (only the member
// count sees that one), the latter inside a struct member, and a list out
// of order.
namespace probe {
struct Gap {
  std::int32_t a = 0;
  std::int32_t unlisted = 0;
  std::int32_t b = 0;
};
template <typename V>
void for_each_member(const Gap& s, V&& v) {
  v(s.a);
  v(s.b);
}
struct InPadding {
  std::uint8_t a = 0;
  std::uint8_t unlisted = 0;
  std::int32_t b = 0;
};
template <typename V>
void for_each_member(const InPadding& s, V&& v) {
  v(s.a);
  v(s.b);
}
struct Swapped {
  std::int32_t a[3]{};
  std::int32_t b = 0;
};
template <typename V>
void for_each_member(const Swapped& s, V&& v) {
  v(s.b);
  v(s.a, 3u, 3u);
}
struct Listed {
  std::uint8_t a = 0;
  double b[2]{};
  std::uint16_t c = 0;
};
template <typename V>
void for_each_member(const Listed& s, V&& v) {
  v(s.a);
  v(s.b, 1u, 2u);
  v(s.c);
}
struct HoldsInPadding {
  std::int32_t a = 0;
  InPadding inner{};
};
template <typename V>
void for_each_member(const HoldsInPadding& s, V&& v) {
  v(s.a);
  v(s.inner);
}
}  // namespace probe

TEST(TableMembers, TheCheckSeesAMemberLeftOutOfItsList) {
  EXPECT_NE(list_mismatch(probe::Gap{}), "");
  EXPECT_NE(list_mismatch(probe::InPadding{}), "");
  EXPECT_NE(list_mismatch(probe::Swapped{}), "");
  EXPECT_NE(list_mismatch(probe::HoldsInPadding{}), "");  // found in the member's own list
  EXPECT_EQ(list_mismatch(probe::Listed{}), "");
}

namespace {

/// A for_each_member visitor that records the bytes in use of each number.
struct UsedBytes {
  const unsigned char* base;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // offset, length
  template <typename T>
  void operator()(const T* first, std::size_t used, std::size_t) {
    if (used > 0u) ranges.push_back({offset_of(first), sizeof(T) * used});
  }
  template <typename T>
  void operator()(const T& member) {
    if constexpr (std::is_arithmetic<T>::value || std::is_enum<T>::value) {
      ranges.push_back({offset_of(&member), sizeof(T)});
    } else {
      for_each_member(member, *this);
    }
  }
  std::size_t offset_of(const void* p) const {
    return static_cast<std::size_t>(static_cast<const unsigned char*>(p) - base);
  }
};

template <typename Scalar>
void expect_scrub_sees_every_byte_in_use() {
  using Table = sf::CoefficientTable<Scalar, 7, 6>;
  static Table t;
  const auto bytes = st::pack(st::make_model(5, 4, st::MeshShape{}, 3u), sc::ScalarKind::kF64);
  ASSERT_EQ(sf::decode_table(bytes.data(), bytes.size(), t), sc::TableStatus::kOk);
  t.scurve.bins = 5;  // an S-curve in use as well (the scrub does not judge values)
  UsedBytes u{reinterpret_cast<const unsigned char*>(&t), {}};
  for_each_member(t, u);
  const sf::ScrubSum sum0 = sf::decoded_checksum(t);
  auto* raw = reinterpret_cast<unsigned char*>(&t);
  std::size_t flips = 0, seen = 0;
  for (const auto& r : u.ranges) {
    for (const std::size_t at : {r.first, r.first + r.second - 1u}) {
      raw[at] ^= 0x10u;
      seen += sf::decoded_checksum(t) != sum0 ? 1u : 0u;
      raw[at] ^= 0x10u;
      ++flips;
    }
  }
  EXPECT_GT(u.ranges.size(), 50u);
  EXPECT_EQ(seen, flips);
  EXPECT_EQ(sf::decoded_checksum(t), sum0);
}

}  // namespace

TEST(TableMembers, TheScrubSeesTheFirstAndLastByteOfEveryRangeInUse) {
  expect_scrub_sees_every_byte_in_use<double>();
  expect_scrub_sees_every_byte_in_use<float>();
  expect_scrub_sees_every_byte_in_use<sf::FixedPx>();
}
