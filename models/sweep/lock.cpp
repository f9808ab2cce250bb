#include "sweep/lock.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace rbsim::sweep {
namespace {

namespace fs = std::filesystem;

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

// Field `n` of /proc/PID/stat (3: the state, 22: the start time in clock ticks after
// boot, which tells a reused pid from the owner); empty when unknown.
std::string stat_field(long pid, int n) {
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string stat;
  if (!std::getline(in, stat)) return "";
  const std::size_t close = stat.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return "";
  std::istringstream fields(stat.substr(close + 1));
  std::string f;
  for (int i = 3; i <= n && fields >> f; ++i) {
    if (i == n) return f;
  }
  return "";
}

std::string start_time(long pid) { return stat_field(pid, 22); }

struct Owner {
  long pid = 0;
  std::string host, start;
};

Owner read_owner(const fs::path& path, bool& readable) {
  Owner o;
  std::ifstream in(path);
  std::string key;
  readable = static_cast<bool>(in);
  while (in >> key) {
    if (key == "pid") in >> o.pid;
    else if (key == "host") in >> o.host;
    else if (key == "start") in >> o.start;
  }
  return o;
}

// False only when the owner is certainly gone (same host).
bool alive(const Owner& o) {
  if (o.host != host_name() || o.pid <= 0) return true;
  if (::kill(static_cast<pid_t>(o.pid), 0) != 0 && errno == ESRCH) return false;
  const std::string state = stat_field(o.pid, 3);
  if (state == "Z" || state == "X") return false;  // killed, not yet reaped
  const std::string now = start_time(o.pid);
  return o.start.empty() || now.empty() || now == o.start;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

SweepLock::SweepLock(const fs::path& dir) : path_(dir / kLockFile) {
  const long pid = ::getpid();
  text_ = fmt::format("pid {}\nhost {}\nstart {}\n", pid, host_name(), start_time(pid));
  const fs::path temp = dir / fmt::format(".{}.tmp-{}", kLockFile, pid);
  {
    std::ofstream out(temp, std::ios::trunc);
    out << text_;
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temp, ignored);
      throw std::runtime_error(fmt::format("{}: cannot write the sweep lock: {}", temp.string(),
                                           std::strerror(errno)));
    }
  }
  for (int attempt = 0;; ++attempt) {
    if (::link(temp.c_str(), path_.c_str()) == 0) break;
    const int err = errno;
    bool readable = false;
    const Owner owner = err == EEXIST ? read_owner(path_, readable) : Owner{};
    if (err != EEXIST || attempt > 0 || !readable || alive(owner)) {
      std::error_code ignored;
      fs::remove(temp, ignored);
      if (err != EEXIST) {
        throw std::runtime_error(fmt::format("{}: cannot create the sweep lock: {}", path_.string(),
                                             std::strerror(err)));
      }
      throw std::runtime_error(fmt::format(
          "{}: another rbsim sweep is writing into this folder (pid {} on host {}; lock {}); "
          "wait for it to end or give another --out",
          dir.string(), owner.pid, owner.host.empty() ? "?" : owner.host, path_.string()));
    }
    // Stale: its owner is gone. Remove it only if it still names that owner, then retry once.
    const std::string stale = slurp(path_);
    std::cerr << fmt::format("rbsim sweep: note: {}: taking over a stale lock of pid {} on host {} "
                             "(its process is gone: a sweep that was killed)\n",
                             path_.string(), owner.pid, owner.host);
    if (slurp(path_) == stale) ::unlink(path_.c_str());
  }
  std::error_code ignored;
  fs::remove(temp, ignored);
}

SweepLock::~SweepLock() {
  if (slurp(path_) == text_) ::unlink(path_.c_str());
}

}  // namespace rbsim::sweep
