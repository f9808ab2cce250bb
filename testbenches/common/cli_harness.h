// Shared helpers of the testbenches that run the real `rbsim` executable: a temporary
// working folder per test, the executable's path (RBSIM_EXE from ctest, else the build's
// own), whole-file reads and one command run with its exit code and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace rbsim::cli_test {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The rbsim under test: $RBSIM_EXE (set by ctest), else the path compiled in as
// RBSIM_EXE_DEFAULT by the test's CMake target.
inline std::string rbsim_exe() {
  const char* env = std::getenv("RBSIM_EXE");
  return env != nullptr && *env != '\0' ? env : RBSIM_EXE_DEFAULT;
}

struct CommandResult {
  int code = -1;
  std::string err;  // stderr
};

// A test whose commands run in a fresh temporary folder, removed afterwards.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "rbsim-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `rbsim ARGS` from the temporary folder, stdout discarded.
  CommandResult rbsim(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = "cd '" + dir_.string() + "' && '" + rbsim_exe() + "' " + args +
                            " > /dev/null 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = slurp(err);
    fs::remove(err);
    return r;
  }

  fs::path dir_;
};

}  // namespace rbsim::cli_test
