// Reading an input file whole, with bounds: a table or a CSV file on
// /dev/zero, a FIFO that never ends or a file with one endless line must end
// in a message naming the file (and the line), never in memory exhaustion.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace starcal::ground {

struct InputLimits {
  std::size_t max_bytes = 0;       ///< refuse a file longer than this
  std::size_t max_line_bytes = 0;  ///< 0: no line rule (binary); else refuse a longer line, naming it
  std::string_view what;           ///< "table", "CSV file": for messages
  std::string_view max_reason;     ///< why max_bytes, for the message
};

/// The longest line a CSV file may hold (1 MiB: 25 000 numeric fields).
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{1} << 20;
/// The largest CSV file read (1 GiB: about 25 million frames).
inline constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;

/// Reads `path` (regular file, FIFO or device) with POSIX calls. Throws
/// std::runtime_error "PATH: reason" (cannot open, is a folder, read error
/// with the system's reason, longer than max_bytes) or "PATH:LINE: reason"
/// (a line longer than max_line_bytes), having read at most one chunk more
/// than the bound.
std::string read_input_file(const std::filesystem::path& path, const InputLimits& limits);

}  // namespace starcal::ground
