// Writing an output so that it is either complete or absent: write to a
// temporary name beside the target, flush, then rename over it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace starcal::ground {

/// Writes `bytes` to `path` atomically. Throws std::runtime_error naming the
/// path and the reason (cannot create, short write, cannot rename); on any
/// failure the temporary is removed and `path` is left as it was.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

/// Several outputs that must appear together or not at all (a fit's table,
/// plots and report): stage() writes each one completely under a temporary
/// name beside its target (throwing, with the path and the reason, on any
/// failure); commit() then renames them all into place. Every byte is on
/// disk before the first rename, so a full disk or a bad path can no longer
/// cost an earlier run's file. Temporaries not committed are removed by the
/// destructor.
class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();

  void stage(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
  void stage(const std::filesystem::path& path, std::string_view text);
  /// Renames every staged file into place, in staging order; returns the
  /// targets. A rename that fails (rare once the bytes are written beside the
  /// target) throws, naming the outputs already in place.
  std::vector<std::filesystem::path> commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // temporary, target
};

}  // namespace starcal::ground
