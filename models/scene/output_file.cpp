#include "scene/output_file.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <stdlib.h>  // mkstemp, mkdtemp (POSIX)
#include <sys/stat.h>
#include <unistd.h>

#include "scene/input_error.h"

namespace rbsim {

namespace fs = std::filesystem;

namespace {

// Live temporary files, for the signal handler: fixed slots of plain characters, so the
// handler touches no allocator and no lock (unlink is async-signal-safe).
constexpr int kSlots = 16;
constexpr std::size_t kPathMax = 4096;
char g_temp_paths[kSlots][kPathMax];
std::atomic<bool> g_temp_used[kSlots];

int register_temp(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_temp_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
      return i;
    }
  }
  return -1;  // more than kSlots live outputs: only the stale sweep will remove it
}

void unregister_temp(int slot) {
  if (slot >= 0) g_temp_used[slot].store(false);
}

int slot_of(const std::string& path) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_temp_used[i].load() && path == g_temp_paths[i]) return i;
  }
  return -1;
}

void on_fatal_signal(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_temp_used[i].load()) ::unlink(g_temp_paths[i]);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};

// "TARGET.tmp-PID-"
std::string temp_prefix(const std::string& target, const char* kind) {
  return target + "." + kind + "-" + std::to_string(::getpid()) + "-";
}

void make_public(const std::string& path, unsigned mode) {
  ::chmod(path.c_str(), static_cast<mode_t>(mode));
}

}  // namespace

namespace {
unsigned process_umask() {
  static const unsigned mask = [] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return static_cast<unsigned>(m);
  }();
  return mask;
}
}  // namespace

unsigned output_file_mode() { return 0666u & ~process_umask(); }

void check_output_path(const std::string& out, const std::vector<std::string>& inputs,
                       const std::string& own_prefix, bool force) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (fs::is_directory(out, ec)) throw InputError(out, "output path is a directory");
  std::vector<std::string> all = inputs;
  for (const std::string& in : input_files_read()) all.push_back(in);
  for (const std::string& in : all) {
    if (fs::exists(in, ec) && fs::equivalent(out, in, ec)) {
      throw InputError(out, "output would overwrite the input file " + in);
    }
  }
  if (force) return;
  std::ifstream existing(out, std::ios::binary);
  std::string first_line;
  std::getline(existing, first_line);
  if (first_line.compare(0, own_prefix.size(), own_prefix) != 0) {
    throw InputError(out, "exists and is not an rbsim output (its first line does not begin "
                          "with '" + own_prefix + "'); use --force to replace it");
  }
}

void check_output_folder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const fs::path root = fs::canonical(dir, ec);
  if (ec) return;
  for (const std::string& in : input_files_read()) {
    const fs::path file = fs::weakly_canonical(in, ec);
    if (ec) continue;
    const auto [end, unused] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
    if (end == root.end()) {
      throw InputError(dir, "the output folder holds the input file " + in +
                                ", which replacing it would delete");
    }
  }
}

void remove_stale_temporaries(const std::string& target) {
  const fs::path t(target);
  const fs::path parent = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  const std::string base = t.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    for (const char* kind : {".tmp-", ".old-"}) {
      const std::string prefix = base + kind;
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      long long pid = 0;
      const std::size_t dash = name.find('-', prefix.size());
      if (dash == std::string::npos ||
          !parse_integer(std::string_view(name).substr(prefix.size(), dash - prefix.size()), pid) ||
          pid <= 0) {
        continue;
      }
      // Alive (or not ours to signal): not stale.
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

void install_cleanup_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : kCleanupSignals) ::sigaction(sig, &sa, nullptr);
}

SignalBlock::SignalBlock() {
  sigset_t block;
  sigemptyset(&block);
  for (int sig : kCleanupSignals) sigaddset(&block, sig);
  ::pthread_sigmask(SIG_BLOCK, &block, &saved_);
}

SignalBlock::~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &saved_, nullptr); }

AtomicOutputFile::AtomicOutputFile(std::string path) : path_(std::move(path)) {
  remove_stale_temporaries(path_);
  std::string pattern = temp_prefix(path_, "tmp") + "XXXXXX";
  const int fd = mkstemp(pattern.data());
  if (fd < 0) {
    throw InputError(path_, std::string("cannot create output: ") + std::strerror(errno));
  }
  temp_path_ = pattern;
  register_temp(temp_path_);
  ::fchmod(fd, static_cast<mode_t>(output_file_mode()));  // mkstemp makes 0600
  file_ = fdopen(fd, "wb");
  if (file_ == nullptr) {
    const int err = errno;
    close(fd);
    discard();
    throw InputError(path_, std::string("cannot open output: ") + std::strerror(err));
  }
}

AtomicOutputFile::~AtomicOutputFile() { discard(); }

void AtomicOutputFile::discard() {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!temp_path_.empty()) {
    std::remove(temp_path_.c_str());
    unregister_temp(slot_of(temp_path_));
    temp_path_.clear();
  }
}

void AtomicOutputFile::write(std::string_view text) {
  if (file_ == nullptr) throw std::logic_error("write after commit");
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) failed_ = true;
}

void AtomicOutputFile::commit() {
  if (file_ == nullptr) throw std::logic_error("commit twice");
  const bool ok = !failed_ && std::fflush(file_) == 0 && std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    discard();
    throw std::runtime_error(path_ + ": cannot write output: " + reason);
  }
  unregister_temp(slot_of(temp_path_));
  temp_path_.clear();
}

OutputFolder::OutputFolder(std::string dir)
    : dir_(fs::absolute(fs::path(std::move(dir))).lexically_normal().string()) {
  // Absolute, so that "." or "x/" name a folder that has a parent and a sibling.
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  const fs::path parent = fs::path(dir_).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  remove_stale_temporaries(dir_);
  std::string pattern = temp_prefix(dir_, "tmp") + "XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) {
    throw fs::filesystem_error("cannot create the output folder", fs::path(dir_),
                               std::error_code(errno, std::generic_category()));
  }
  temp_path_ = pattern;
  make_public(temp_path_, 0777u & ~process_umask());  // mkdtemp makes 0700
}

OutputFolder::~OutputFolder() {
  if (!temp_path_.empty()) {
    std::error_code ignored;
    fs::remove_all(temp_path_, ignored);
  }
}

void OutputFolder::commit() {
  std::error_code ec;
  std::string old;
  if (fs::exists(dir_, ec)) {
    old = temp_prefix(dir_, "old") + "XXXXXX";
    // A unique name for the old folder: mkdtemp reserves it, rename replaces the empty one.
    if (mkdtemp(old.data()) == nullptr || std::rename(dir_.c_str(), old.c_str()) != 0) {
      throw std::runtime_error(dir_ + ": cannot replace the old folder: " + std::strerror(errno));
    }
  }
  if (std::rename(temp_path_.c_str(), dir_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    if (!old.empty()) std::rename(old.c_str(), dir_.c_str());  // put the old one back
    throw std::runtime_error(dir_ + ": cannot write the output folder: " + reason);
  }
  temp_path_.clear();
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace rbsim
