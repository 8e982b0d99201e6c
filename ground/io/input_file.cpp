#include "starcal/ground/io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace starcal::ground {

namespace {

/// Closes the descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string size_text(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 30) && bytes % (std::size_t{1} << 30) == 0) {
    return std::to_string(bytes >> 30) + " GiB";
  }
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0) {
    return std::to_string(bytes >> 20) + " MiB";
  }
  return std::to_string(bytes) + " bytes";
}

}  // namespace

std::string read_input_file(const std::filesystem::path& path, const InputLimits& lim) {
  const std::string name = path.string();
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (f.fd < 0) throw std::runtime_error(name + ": cannot open the " + std::string(lim.what) + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    throw std::runtime_error(name + ": cannot read the " + std::string(lim.what) + ": it is a folder, not a file");
  }
  std::string text;
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    text.reserve(std::min(static_cast<std::size_t>(st.st_size), lim.max_bytes) + 1);
  }
  constexpr std::size_t kChunk = 64 * 1024;
  char buf[kChunk];
  std::size_t line = 1, line_start = 0;  // 1-based line number and offset of the line being read
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, kChunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      throw std::runtime_error(name + ": cannot read the " + std::string(lim.what) + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    const std::size_t base = text.size();
    text.append(buf, static_cast<std::size_t>(n));
    if (lim.max_line_bytes > 0) {
      for (std::size_t k = base; k < text.size(); ++k) {
        if (text[k] != '\n') continue;
        ++line;
        line_start = k + 1;
      }
      if (text.size() - line_start > lim.max_line_bytes) {
        throw std::runtime_error(name + ":" + std::to_string(line) + ": line longer than " +
                                 size_text(lim.max_line_bytes) + " (no line end); not a " + std::string(lim.what));
      }
    }
    if (text.size() > lim.max_bytes) {
      throw std::runtime_error(name + ": longer than " + size_text(lim.max_bytes) + ", " +
                               std::string(lim.max_reason) + "; not read further");
    }
  }
  return text;
}

}  // namespace starcal::ground
