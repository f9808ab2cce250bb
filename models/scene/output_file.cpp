#include "scene/output_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <stdlib.h>  // mkstemp (POSIX)
#include <unistd.h>  // close

#include "scene/input_error.h"

namespace rbsim {

namespace fs = std::filesystem;

void check_output_path(const std::string& out, const std::vector<std::string>& inputs,
                       const std::string& own_prefix, bool force) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (fs::is_directory(out, ec)) throw InputError(out, "output path is a directory");
  for (const std::string& in : inputs) {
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

AtomicOutputFile::AtomicOutputFile(std::string path) : path_(std::move(path)) {
  std::string pattern = path_ + ".tmp-XXXXXX";
  const int fd = mkstemp(pattern.data());
  if (fd < 0) {
    throw InputError(path_, std::string("cannot create output: ") + std::strerror(errno));
  }
  temp_path_ = pattern;
  file_ = fdopen(fd, "wb");
  if (file_ == nullptr) {
    close(fd);
    std::remove(temp_path_.c_str());
    throw InputError(path_, std::string("cannot open output: ") + std::strerror(errno));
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
  temp_path_.clear();
}

}  // namespace rbsim
