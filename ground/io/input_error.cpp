#include "starcal/ground/io/input_error.hpp"

#include <cstdio>
#include <stdexcept>

namespace starcal::ground {

void fail_at(std::string_view source, std::size_t line, const std::string& reason) {
  throw std::runtime_error(std::string(source) + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           reason);
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace starcal::ground
