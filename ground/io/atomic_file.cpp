#include "starcal/ground/io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

namespace starcal::ground {

namespace {

std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  std::random_device rd;
  const auto tag = std::to_string(rd() & 0xFFFFFFu);
  auto tmp = path;
  tmp += ".tmp-" + tag;
  return tmp;
}

std::span<const std::uint8_t> bytes_of(std::string_view text) {
  return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

/// Writes bytes to tmp completely (flushed and closed) or throws naming path.
void write_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path,
                     std::span<const std::uint8_t> bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(path.string() + ": cannot write: it is a folder");
  }
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
  }
  const std::size_t written = bytes.empty() ? 0 : std::fwrite(bytes.data(), 1, bytes.size(), f);
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != bytes.size() || !flushed || !closed) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path.string() + ": short write: " + std::strerror(err));
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  const auto tmp = temporary_beside(path);
  write_temporary(tmp, path, bytes);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  write_file_atomically(path, bytes_of(text));
}

StagedOutputs::~StagedOutputs() {
  for (const auto& [tmp, target] : staged_) std::remove(tmp.c_str());
}

void StagedOutputs::stage(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  const auto tmp = temporary_beside(path);
  write_temporary(tmp, path, bytes);
  staged_.emplace_back(tmp, path);
}

void StagedOutputs::stage(const std::filesystem::path& path, std::string_view text) { stage(path, bytes_of(text)); }

std::vector<std::filesystem::path> StagedOutputs::commit() {
  std::vector<std::filesystem::path> done;
  while (!staged_.empty()) {
    const auto [tmp, target] = staged_.front();
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
      std::string placed;
      for (const auto& p : done) placed += (placed.empty() ? "" : ", ") + p.string();
      throw std::runtime_error(target.string() + ": cannot rename into place: " + ec.message() +
                               (placed.empty() ? std::string() : " (already in place: " + placed + ")"));
    }
    staged_.erase(staged_.begin());
    done.push_back(target);
  }
  return done;
}

}  // namespace starcal::ground
