// Shared helpers of the testbenches that work on files in a temporary folder: whole-file
// reads, CSV cells, and a fixture that makes a fresh folder per test and removes it after.
// Needs nothing compiled in (the in-process tests use it too; cli_harness.h adds the
// executable).
#pragma once

#include <stdlib.h>  // mkdtemp (POSIX)

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace rbsim::cli_test {

namespace fs = std::filesystem;

// The whole file as bytes; "" when it cannot be read.
inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One CSV line's cells (no quoting: rbsim's CSVs hold numbers and bare words only).
inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// `text` without the lines `drop` selects (e.g. stats.txt without its wall-clock lines),
// each kept line ending in a newline.
template <class Drop>
std::string without_lines(const std::string& text, Drop drop) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (!drop(line)) out += line + "\n";
  }
  return out;
}

// A test with a fresh temporary folder dir_, removed (with all it holds) afterwards.
class TempFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "rbsim-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `text` to dir_/name (bytes as given); returns the file's path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  fs::path dir_;
};

}  // namespace rbsim::cli_test
