// Shared helpers of the testbenches that run the real `rbsim` executable: the executable's
// path (RBSIM_EXE from ctest, else the build's own) and one command run from the test's
// temporary folder with its exit code, stdout and stderr. The target compiles in
// RBSIM_EXE_DEFAULT and adds testbenches/common to its include path.
#pragma once

#include <sys/wait.h>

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
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
};

}  // namespace rbsim::cli_test
