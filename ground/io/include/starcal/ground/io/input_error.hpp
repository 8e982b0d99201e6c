// How every reader of user files says what is wrong: "FILE:LINE: reason"
// (or "FILE: reason" when no line applies, never ":0:"), numbers in %.6g.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace starcal::ground {

/// Throws std::runtime_error("SOURCE:LINE: reason"); line 0 omits the line.
[[noreturn]] void fail_at(std::string_view source, std::size_t line, const std::string& reason);

/// A number as messages print it: %.6g, or the shortest text that reads back
/// as the same double when six digits would round it (-100.0001, not -100).
std::string number_text(double v);

}  // namespace starcal::ground
