#include "starcal/ground/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>

namespace starcal::ground {

namespace {

namespace fs = std::filesystem;

// --- temporaries removed on SIGINT / SIGTERM / SIGHUP ------------------------
//
// The handler may run at any instruction of the main program, so it only
// reads a fixed array of atomic pointers to NUL-terminated names (lock-free
// atomics are async-signal-safe) and calls unlink(), sigaction() and raise().
// A name is stored before its file is created and cleared after the file is
// renamed or removed; the string itself is freed only after its slot is
// cleared, so the handler never reads freed memory.

constexpr std::size_t kCleanupSlots = 256;
std::array<std::atomic<const char*>, kCleanupSlots> g_cleanup{};
static_assert(std::atomic<const char*>::is_always_lock_free);
constexpr std::array<int, 3> kCleanupSignals{SIGINT, SIGTERM, SIGHUP};

extern "C" void remove_temporaries_and_reraise(int sig) {
  const int saved_errno = errno;
  for (auto& slot : g_cleanup) {
    const char* name = slot.load();
    if (name != nullptr) ::unlink(name);
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  errno = saved_errno;
  ::raise(sig);  // delivered on return from the handler: the usual exit status of the signal
}

void install_cleanup_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring it
      if (old.sa_handler != SIG_DFL) continue;  // the embedding program has its own handler
      struct sigaction act {};
      act.sa_handler = remove_temporaries_and_reraise;
      sigemptyset(&act.sa_mask);
      for (int s : kCleanupSignals) sigaddset(&act.sa_mask, s);
      act.sa_flags = 0;
      ::sigaction(sig, &act, nullptr);
    }
  });
}

/// Holds SIGINT/SIGTERM/SIGHUP back for its lifetime (a pending one is
/// delivered, and runs the cleanup, when it ends).
class SignalsHeld {
 public:
  SignalsHeld() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : kCleanupSignals) sigaddset(&set, s);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalsHeld() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

 private:
  sigset_t old_;
};

int register_temporary(const fs::path& tmp) {
  install_cleanup_handler();
  char* copy = ::strdup(tmp.c_str());
  if (copy == nullptr) throw std::runtime_error(tmp.parent_path().string() + ": out of memory");
  for (std::size_t k = 0; k < kCleanupSlots; ++k) {
    const char* expected = nullptr;
    if (g_cleanup[k].compare_exchange_strong(expected, copy)) return static_cast<int>(k);
  }
  std::free(copy);
  throw std::logic_error("more than 256 outputs staged at once");
}

void unregister_temporary(int slot) {
  if (slot < 0) return;
  const char* name = g_cleanup[static_cast<std::size_t>(slot)].exchange(nullptr);
  std::free(const_cast<char*>(name));
}

// --- folder locks ----------------------------------------------------------
//
// An exclusive flock() on each output folder while a set is written. Locks
// are counted per folder within the process, so that nested writers (a
// command writing into a folder another of its steps also writes into) do
// not wait on themselves.

using FolderKey = std::pair<dev_t, ino_t>;
struct FolderLock {
  int fd = -1;
  int count = 0;
};
std::mutex g_lock_mutex;
std::map<FolderKey, FolderLock> g_locks;
std::map<int, FolderKey> g_lock_of_handle;
int g_next_handle = 0;

constexpr auto kLockWait = std::chrono::seconds(3);

/// The folder an output goes into, or its nearest existing ancestor (a plot
/// folder that is still to be created).
fs::path existing_folder_of(const fs::path& output) {
  fs::path p = fs::absolute(output).parent_path();
  struct stat st {};
  while (!p.empty() && ::stat(p.c_str(), &st) != 0) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  return p;
}

/// Locks `folder` (throws when another process holds it for longer than
/// kLockWait); returns a handle for unlock_folder, or -1 when the folder
/// cannot be locked at all (no read permission, a file system without
/// locks): the outputs are then written unlocked, as before.
int lock_folder(const fs::path& folder) {
  struct stat st {};
  if (::stat(folder.c_str(), &st) != 0) return -1;
  const FolderKey key{st.st_dev, st.st_ino};
  std::lock_guard<std::mutex> g(g_lock_mutex);
  auto it = g_locks.find(key);
  if (it == g_locks.end()) {
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return -1;
    const auto deadline = std::chrono::steady_clock::now() + kLockWait;
    for (;;) {
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) break;
      if (errno != EWOULDBLOCK && errno != EINTR) {
        ::close(fd);
        return -1;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        ::close(fd);
        throw std::runtime_error(folder.string() +
                                 ": another starcal run is writing its outputs in this folder (waited 3 s); "
                                 "nothing written");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    it = g_locks.emplace(key, FolderLock{fd, 0}).first;
  }
  ++it->second.count;
  const int handle = g_next_handle++;
  g_lock_of_handle.emplace(handle, key);
  return handle;
}

void unlock_folder(int handle) {
  if (handle < 0) return;
  std::lock_guard<std::mutex> g(g_lock_mutex);
  const auto h = g_lock_of_handle.find(handle);
  if (h == g_lock_of_handle.end()) return;
  const auto it = g_locks.find(h->second);
  g_lock_of_handle.erase(h);
  if (it == g_locks.end()) return;
  if (--it->second.count == 0) {
    ::close(it->second.fd);  // closing the last descriptor releases the flock
    g_locks.erase(it);
  }
}

// --- path identity -----------------------------------------------------------

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// What a path designates: the file it reaches (device, inode), or, for a
/// file still to be created, its folder and its name.
struct FileIdentity {
  dev_t dev = 0;
  ino_t ino = 0;
  std::string name;  ///< empty for an existing file
  bool operator==(const FileIdentity& o) const { return dev == o.dev && ino == o.ino && name == o.name; }
};

// --- where an output's bytes go --------------------------------------------
//
// An output is written by renaming a new file onto its path, so a path that
// is a symbolic link would lose the link and never reach what it points at:
// /dev/stdout (a link to /proc/self/fd/1) would be replaced by a regular
// file, under root the system's own. So the path is followed link by link:
// a link that ends at a regular file is written through (the file it leads
// to is replaced, the link stays); a link to anything else, a dangling link,
// and any hop that lies in a system folder are refused.

/// Folders no output ever goes into (nor any folder under them).
constexpr std::array<std::string_view, 12> kSystemFolders{"/bin", "/boot", "/dev",  "/etc",   "/lib", "/lib32",
                                                           "/lib64", "/libx32", "/proc", "/sbin", "/sys", "/usr"};
constexpr int kMaxLinkHops = 40;  // as the kernel's ELOOP limit

/// The system folder `folder` (a canonical path) is in, or "" (also "/" itself).
std::string system_folder_of(const fs::path& folder) {
  const std::string f = folder.lexically_normal().string();
  if (f == "/") return "/";
  for (std::string_view s : kSystemFolders) {
    if (f.compare(0, s.size(), s) == 0 && (f.size() == s.size() || f[s.size()] == '/')) return std::string(s);
  }
  return {};
}

[[noreturn]] void refuse_output(const FileRole& out, const std::string& why) {
  throw std::runtime_error(out.path.string() + ": refusing to write the " + out.role + ": " + why +
                           "; nothing written");
}

/// Refuses a hop `p` (the output itself at hop 0, else where a link leads)
/// that lies in a system folder.
void refuse_system_folder(const FileRole& out, const fs::path& p, int hop) {
  std::error_code ec;
  fs::path folder = fs::weakly_canonical(p.parent_path(), ec);
  if (ec) folder = p.parent_path();
  const std::string sys = system_folder_of(folder);
  if (sys.empty()) return;
  const std::string where = hop == 0 ? "it is in " + folder.string() : "it leads to " + p.string();
  const bool descriptor = sys == "/proc" || p.string().rfind("/dev/fd", 0) == 0 ||
                          p.string().rfind("/dev/std", 0) == 0;
  refuse_output(out, where + ", under the system folder " + sys +
                         (descriptor ? " (standard output and open descriptors such as /dev/stdout or "
                                       "/proc/self/fd/N are not files; starcal writes an output by replacing "
                                       "a file, so name a file)"
                                     : " (starcal writes an output by replacing a file and never replaces "
                                       "one there; name a file in a folder of yours)"));
}

/// The path whose file an output replaces: the output itself, or the
/// regular file its chain of symbolic links ends at. Throws (naming the
/// output) on a system folder, on a dangling link, on a chain longer than 40
/// links, and when what exists there is not a regular file.
fs::path write_target(const FileRole& out) {
  fs::path p = fs::absolute(out.path);
  for (int hop = 0; hop <= kMaxLinkHops; ++hop) {
    struct stat st {};
    const bool exists = ::lstat(p.c_str(), &st) == 0;
    if (exists && !S_ISLNK(st.st_mode) && !S_ISREG(st.st_mode)) {
      refuse_output(out, (hop == 0 ? std::string("it exists and is ")
                                   : "it is a symbolic link to " + p.string() + ", which is ") +
                             kind_of(st.st_mode) + ", not a regular file");
    }
    refuse_system_folder(out, p, hop);
    if (!exists) {
      if (hop == 0) return p;  // a new file
      refuse_output(out, "it is a symbolic link to " + p.string() +
                             ", which does not exist (a dangling link is never replaced nor followed)");
    }
    if (S_ISREG(st.st_mode)) return p;
    std::error_code ec;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) refuse_output(out, "cannot read the symbolic link " + p.string() + ": " + ec.message());
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  refuse_output(out, "more than 40 symbolic links in a row");
}

/// Identity of an output (of the file it replaces); throws as write_target.
FileIdentity output_identity(const FileRole& out) {
  const fs::path target = write_target(out);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) return {st.st_dev, st.st_ino, {}};
  struct stat pst {};
  if (::stat(target.parent_path().c_str(), &pst) == 0) return {pst.st_dev, pst.st_ino, target.filename().string()};
  return {0, 0, target.lexically_normal().string()};  // folder still to be created: its spelling
}

std::span<const std::uint8_t> bytes_of(std::string_view text) {
  return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

/// A fresh temporary beside `target`, created exclusively (mode 0666 less the
/// umask, as a plain fopen would give), registered for the signal cleanup.
int create_temporary(const fs::path& target, fs::path& tmp, int& slot) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  static std::mt19937_64 rng(std::random_device{}() ^
                             static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name(kTemporaryPrefix);
    for (int k = 0; k < 6; ++k) name += kAlphabet[rng() % (sizeof kAlphabet - 1)];
    tmp = folder / name;
    const SignalsHeld held;  // no signal between creating the file and registering it
    slot = register_temporary(tmp);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    const int err = errno;
    unregister_temporary(slot);
    slot = -1;
    if (err != EEXIST) {
      throw std::runtime_error(target.string() + ": cannot write: " + std::strerror(err) + "; nothing written");
    }
  }
  throw std::runtime_error(target.string() + ": cannot write: no free temporary name in " + folder.string());
}

/// Writes bytes to a new temporary beside `target`, completely and flushed to
/// the disk, or throws naming target (the temporary removed).
void write_temporary(const fs::path& target, std::span<const std::uint8_t> bytes, fs::path& tmp, int& slot) {
  const int fd = create_temporary(target, tmp, slot);
  std::size_t done = 0;
  int err = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : ENOSPC;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    unregister_temporary(slot);
    slot = -1;
    throw std::runtime_error(target.string() + ": short write: " + std::strerror(err) + "; nothing written");
  }
}

}  // namespace

void check_output_folder(const FileRole& folder) {
  std::error_code ec;
  fs::path real = fs::weakly_canonical(fs::absolute(folder.path), ec);
  if (ec) real = fs::absolute(folder.path).lexically_normal();
  const std::string sys = system_folder_of(real);
  if (!sys.empty()) {
    refuse_output(folder, "it is " + (real == fs::path(sys) ? std::string() : "in ") + real.string() +
                              (sys == "/" ? ", the root folder" : ", under the system folder " + sys) +
                              " (outputs go into a folder of yours)");
  }
  struct stat st {};
  if (::stat(real.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    refuse_output(folder, std::string("it exists and is ") + (S_ISREG(st.st_mode) ? "a regular file" : kind_of(st.st_mode)) +
                              ", not a folder");
  }
}

void check_output_paths(std::span<const FileRole> inputs, std::span<const FileRole> outputs) {
  std::vector<std::pair<FileIdentity, const FileRole*>> seen;
  for (const auto& in : inputs) {
    if (in.path.empty()) continue;
    struct stat st {};
    if (::stat(in.path.c_str(), &st) != 0) continue;
    seen.push_back({FileIdentity{st.st_dev, st.st_ino, {}}, &in});
  }
  const std::size_t n_inputs = seen.size();
  for (const auto& out : outputs) {
    const FileIdentity id = output_identity(out);
    for (std::size_t k = 0; k < seen.size(); ++k) {
      if (!(seen[k].first == id)) continue;
      const FileRole& other = *seen[k].second;
      if (k < n_inputs) {
        throw std::runtime_error(out.path.string() + ": refusing to write the " + out.role +
                                 ": it is the same file as the " + other.role + " " + other.path.string() +
                                 " (read by this command); nothing written");
      }
      throw std::runtime_error(out.path.string() + ": refusing to write: the " + other.role + " " +
                               other.path.string() + " and the " + out.role +
                               " are the same file; nothing written");
    }
    seen.push_back({id, &out});
  }
}

StagedOutputs::StagedOutputs(std::span<const FileRole> inputs, std::span<const FileRole> outputs)
    : outputs_(outputs.begin(), outputs.end()) {
  check_output_paths(inputs, outputs);
  // Lock each distinct folder once, in a fixed order (device, inode).
  std::vector<std::tuple<dev_t, ino_t, fs::path>> folders;
  for (const auto& o : outputs_) {
    const fs::path f = existing_folder_of(write_target(o));
    struct stat st {};
    if (::stat(f.c_str(), &st) == 0) folders.emplace_back(st.st_dev, st.st_ino, f);
  }
  std::sort(folders.begin(), folders.end());
  folders.erase(std::unique(folders.begin(), folders.end(),
                            [](const auto& a, const auto& b) {
                              return std::get<0>(a) == std::get<0>(b) && std::get<1>(a) == std::get<1>(b);
                            }),
                folders.end());
  try {
    for (const auto& f : folders) locks_.push_back(lock_folder(std::get<2>(f)));
    // Under the lock: the same checks again (another run may have changed
    // the folder since the command's first check).
    check_output_paths(inputs, outputs);
  } catch (...) {
    for (int h : locks_) unlock_folder(h);
    throw;
  }
}

StagedOutputs::~StagedOutputs() {
  for (auto& s : staged_) {
    ::unlink(s.temporary.c_str());
    unregister_temporary(s.slot);
  }
  for (int h : locks_) unlock_folder(h);
}

void StagedOutputs::stage(const fs::path& path, std::span<const std::uint8_t> bytes) {
  const auto it = std::find_if(outputs_.begin(), outputs_.end(), [&](const FileRole& o) { return o.path == path; });
  if (it == outputs_.end()) throw std::logic_error(path.string() + ": staged but not declared as an output");
  Staged s;
  s.shown = path;
  s.target = write_target(*it);  // still not a folder, FIFO, device, socket or system file
  write_temporary(s.target, bytes, s.temporary, s.slot);
  staged_.push_back(std::move(s));
}

void StagedOutputs::stage(const fs::path& path, std::string_view text) { stage(path, bytes_of(text)); }

std::vector<fs::path> StagedOutputs::commit() {
  std::vector<fs::path> done;
  const SignalsHeld held;  // SIGINT/SIGTERM: the old set or the new one, never half of each
  while (!staged_.empty()) {
    const Staged s = staged_.front();
    std::error_code ec;
    fs::rename(s.temporary, s.target, ec);
    if (ec) {
      std::string placed;
      for (const auto& p : done) placed += (placed.empty() ? "" : ", ") + p.string();
      throw std::runtime_error(s.shown.string() + ": cannot rename into place: " + ec.message() +
                               (placed.empty() ? std::string("; nothing written")
                                               : " (already in place: " + placed + ")"));
    }
    unregister_temporary(s.slot);
    staged_.erase(staged_.begin());
    done.push_back(s.shown);
  }
  return done;
}

const fs::path& StagedOutputs::staged_file(const fs::path& path) const {
  const auto it = std::find_if(staged_.begin(), staged_.end(), [&](const Staged& s) { return s.shown == path; });
  if (it == staged_.end()) throw std::logic_error(path.string() + ": not staged");
  return it->temporary;
}

void write_file_atomically(const fs::path& path, std::span<const std::uint8_t> bytes,
                           std::span<const FileRole> inputs) {
  const FileRole out[] = {{path, "output"}};
  StagedOutputs set(inputs, out);
  set.stage(path, bytes);
  set.commit();
}

void write_file_atomically(const fs::path& path, std::string_view text, std::span<const FileRole> inputs) {
  write_file_atomically(path, bytes_of(text), inputs);
}

}  // namespace starcal::ground
