// Writing an output so that it is either complete or absent: write to a
// temporary name beside the target, flush, then rename over it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace starcal::ground {

/// Writes `bytes` to `path` atomically. Throws std::runtime_error naming the
/// path and the reason (cannot create, short write, cannot rename); on any
/// failure the temporary is removed and `path` is left as it was.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace starcal::ground
