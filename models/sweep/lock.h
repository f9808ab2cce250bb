// The sweep folder's lock (DIR/sweep.lock): one `rbsim sweep` at a time writes into a
// folder. The file holds the owner's pid, host and process start time; it is created
// whole and atomically (written beside it, then link(2), which fails when it exists) and
// removed when the sweep ends (also when stopped by SIGINT/SIGTERM, which the sweep turns
// into a normal return). A lock whose owner is gone (same host, no such process, or the
// pid now names a process started at another time) is stale and taken over with a note
// on stderr; a kill -9 leaves one.
#pragma once

#include <filesystem>
#include <string>

namespace rbsim::sweep {

class SweepLock {
 public:
  // Takes DIR/sweep.lock (DIR must exist). Throws std::runtime_error naming the folder and
  // the owner when a live sweep holds it. Prints "rbsim sweep: note: ..." on `note_to`
  // (stderr) when it takes over a stale lock.
  explicit SweepLock(const std::filesystem::path& dir);
  ~SweepLock();  // removes the lock if it is still this process's
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string text_;  // what this process wrote
};

// The lock file's name inside a sweep folder.
inline constexpr const char* kLockFile = "sweep.lock";

}  // namespace rbsim::sweep
