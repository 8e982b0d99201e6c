#include "starcal/ground/io/input_error.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace starcal::ground {

void fail_at(std::string_view source, std::size_t line, const std::string& reason) {
  throw std::runtime_error(std::string(source) + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           reason);
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  // Six digits unless they would round the value onto something else
  // (-100.0001 printed as -100 beside the limit -100 hides why it is out of
  // range): then the shortest text that reads back as the same double.
  if (std::strtod(buf, nullptr) != v && std::isfinite(v)) {
    const auto r = std::to_chars(buf, buf + sizeof buf - 1, v);
    *r.ptr = '\0';
  }
  return buf;
}

}  // namespace starcal::ground
