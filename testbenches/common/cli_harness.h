// Shared helpers of the testbenches that run the real `rbsim` executable: the executable's
// path (RBSIM_EXE from ctest, else the build's own) and one command run from the test's
// temporary folder with its exit code, stdout and stderr. The target compiles in
// RBSIM_EXE_DEFAULT and adds testbenches/common to its include path.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "temp_folder.h"

namespace rbsim::cli_test {

// The rbsim under test: $RBSIM_EXE (set by ctest), else the path compiled in as
// RBSIM_EXE_DEFAULT by the test's CMake target.
inline std::string rbsim_exe() {
  const char* env = std::getenv("RBSIM_EXE");
  return env != nullptr && *env != '\0' ? env : RBSIM_EXE_DEFAULT;
}

// The lines of `text` (a command's stderr), without their newlines.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The asan build's rbsim may print ASan's three-line warning that it ignores a
// no-return on a stack it does not know (SystemC's coroutine stacks: the
// interceptor_name:sigaltstack suppression of tools/sanitizers/asan.supp): the commands'
// own stderr is what is left.
inline std::string without_asan_no_return_warning(const std::string& text) {
  std::string kept;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find("WARNING: ASan is ignoring requested __asan_handle_no_return") != std::string::npos ||
        line == "False positive error reports may follow" ||
        line == "For details see https://github.com/google/sanitizers/issues/189")
      continue;
    kept += line + "\n";
  }
  return kept;
}

// Starts `rbsim ARGS` in `dir` (stdout and stderr to dir/stdout.txt and dir/stderr.txt)
// and returns its pid at once: for tests that signal the command while it runs.
inline pid_t start_rbsim(const fs::path& dir, const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(99);
    if (std::freopen("stdout.txt", "w", stdout) == nullptr) _exit(97);
    if (std::freopen("stderr.txt", "w", stderr) == nullptr) _exit(97);
    std::vector<std::string> all = {rbsim_exe()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(98);
  }
  return pid;
}

struct CommandResult {
  int code = -1;    // exit code; -1 when killed by a signal
  std::string out;  // stdout
  std::string err;  // stderr
};

// A test whose rbsim commands run in a fresh temporary folder, removed afterwards.
class CliTest : public TempFolderTest {
 protected:
  // `rbsim ARGS` from the temporary folder.
  CommandResult rbsim(const std::string& args) const { return rbsim_env("", args); }

  // `ENV rbsim ARGS` from the temporary folder; `env` is a shell prefix (NAME=value ...).
  // stdout and stderr go through files (not a pipe) so that neither can fill and block.
  CommandResult rbsim_env(const std::string& env, const std::string& args) const {
    const fs::path out = dir_ / ".rbsim-stdout", err = dir_ / ".rbsim-stderr";
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" + rbsim_exe() + "' " +
                            args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = without_asan_no_return_warning(slurp(err));
    fs::remove(out);
    fs::remove(err);
    return r;
  }
};

}  // namespace rbsim::cli_test
