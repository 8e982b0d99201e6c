// Writing outputs so that each is either complete or absent, and so that no
// output ever lands on an input or on another output: every command that
// writes goes through StagedOutputs (or write_file_atomically, a set of one).
//
// The rules, all applied before the first byte is written:
//  - an output that is the same file as an input (same device and inode,
//    whether reached through a symbolic link, a hard link or another
//    spelling of the path) or as another output is refused;
//  - an output that exists and is not a regular file (folder, FIFO,
//    character or block device, socket) is refused, saying which; this is
//    decided with stat(), never by opening the path (opening a FIFO blocks);
//  - an output that is a symbolic link is followed: a chain of links that
//    ends at a regular file is written through (that file is replaced, the
//    links stay); a link to anything else, a dangling link, and an output
//    or a link hop in a system folder (/, /bin, /boot, /dev, /etc, /lib*,
//    /proc, /sbin, /sys, /usr) are refused: /dev/stdout, /dev/fd/N and
//    /proc/self/fd/N are never replaced by a file, and a plot folder /dev
//    never receives one;
//  - the output folders are locked (flock) while the set is written, so two
//    runs writing the same outputs cannot interleave their files;
//  - each output is written completely under a short temporary name
//    (".sc-XXXXXX") in its own folder, then all are renamed into place; the
//    temporaries are removed on failure, on SIGINT, SIGTERM and SIGHUP.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace starcal::ground {

/// A file a command reads or writes, with what it is for messages
/// ("campaign", "table", "report", "plot", ...).
struct FileRole {
  std::filesystem::path path;
  std::string role;
};

/// Throws std::runtime_error ("PATH: reason; nothing written") when an output
/// is the same file as an input or as another output, or exists and is not a
/// regular file. Inputs that do not exist are skipped (their reader reports
/// them). Never opens a path.
void check_output_paths(std::span<const FileRole> inputs, std::span<const FileRole> outputs);

/// Throws std::runtime_error ("PATH: refusing to write the ROLE: reason;
/// nothing written") when an output folder (a plot folder, --out of
/// simulate or demo, a table folder) is, or leads through links into, a
/// system folder (see above), or exists and is not a folder. Called before
/// the folder is created, so that nothing is ever created there.
void check_output_folder(const FileRole& folder);

/// The prefix of every temporary name, so that a temporary left by a kill -9
/// is recognisable: ".sc-" followed by 6 letters or digits.
inline constexpr std::string_view kTemporaryPrefix = ".sc-";

/// Several outputs that must appear together or not at all (a fit's table,
/// plots and report): the constructor checks the paths (check_output_paths)
/// and locks the output folders; stage() writes one output completely under
/// a temporary name beside its target (throwing, with the path and the
/// reason, on any failure); commit() renames them all into place with
/// SIGINT/SIGTERM/SIGHUP held back, so that such a signal leaves either the
/// old set or the new one. Temporaries not committed are removed by the
/// destructor (and by the signal handler). The lock is released by the
/// destructor.
class StagedOutputs {
 public:
  StagedOutputs(std::span<const FileRole> inputs, std::span<const FileRole> outputs);
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();

  /// `path` must be one of the outputs given to the constructor.
  void stage(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
  void stage(const std::filesystem::path& path, std::string_view text);
  /// Renames every staged file into place, in staging order; returns the
  /// targets. A rename that fails (rare once the bytes are written beside the
  /// target) throws, naming the outputs already in place.
  std::vector<std::filesystem::path> commit();
  /// The temporary holding what was staged for `path` until commit(), so
  /// that a later step of the same command can read it (`demo` fits the
  /// files it has simulated before any of them is in place). Throws
  /// std::logic_error when `path` is not staged.
  const std::filesystem::path& staged_file(const std::filesystem::path& path) const;

 private:
  struct Staged {
    std::filesystem::path temporary, target;  ///< target: the file replaced (a link's end)
    std::filesystem::path shown;               ///< the output as the user named it
    int slot = -1;  ///< cleanup slot of the signal handler
  };
  std::vector<FileRole> outputs_;
  std::vector<Staged> staged_;
  std::vector<int> locks_;  ///< folder lock handles (see atomic_file.cpp)
};

/// Writes one output atomically (a StagedOutputs of one), after checking it
/// against `inputs`. Throws std::runtime_error naming the path and the reason;
/// on any failure `path` is left as it was.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes,
                           std::span<const FileRole> inputs = {});
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::span<const FileRole> inputs = {});

}  // namespace starcal::ground
