#include "scene/input_error.h"

#include <algorithm>
#include <cctype>
#include <mutex>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "scene/resource_limits.h"

namespace rbsim {

namespace {

// Length of the valid UTF-8 sequence at s[i], 0 if there is none.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  if (c >= 0xc2 && c <= 0xdf) n = 2;
  else if (c >= 0xe0 && c <= 0xef) n = 3;
  else if (c >= 0xf0 && c <= 0xf4) n = 4;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
  }
  if (c == 0xe0 && byte(i + 1) < 0xa0) return 0;  // overlong
  if (c == 0xed && byte(i + 1) > 0x9f) return 0;  // surrogate
  if (c == 0xf0 && byte(i + 1) < 0x90) return 0;  // overlong
  if (c == 0xf4 && byte(i + 1) > 0x8f) return 0;  // above U+10FFFF
  return n;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_length(text, i) : 0; n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out += fmt::format("\\x{:02x}", c);
      ++i;
    }
  }
  return out;
}

InputError::InputError(std::string where, const std::string& problem)
    : std::runtime_error(printable(where) + ": " + printable(problem)),
      where_(std::move(where)),
      problem_(problem) {}

InputError InputError::at(const std::string& file, int line, const std::string& problem) {
  return InputError(line > 0 ? file + ":" + std::to_string(line) : file, problem);
}

namespace {
std::mutex g_inputs_mutex;
std::vector<std::string> g_inputs;
}  // namespace

std::vector<std::string> input_files_read() {
  const std::lock_guard<std::mutex> lock(g_inputs_mutex);
  return g_inputs;
}

std::string read_text_file(const std::string& path) {
  {
    const std::lock_guard<std::mutex> lock(g_inputs_mutex);
    if (std::find(g_inputs.begin(), g_inputs.end(), path) == g_inputs.end()) g_inputs.push_back(path);
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path, "is a folder, not a file");
  // A regular file's size is checked before reading; a pipe or device (/dev/zero) is read
  // up to the limit and refused past it.
  const std::uint64_t max_bytes = limit(LimitId::input_bytes);
  if (S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    throw InputError(path, limit_problem(LimitId::input_bytes, "its size in bytes",
                                         static_cast<std::uint64_t>(st.st_size)));
  }
  std::string text;
  if (S_ISREG(st.st_mode)) text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t k = ::read(fd, buf, sizeof(buf));
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) throw InputError(path, std::string("read error: ") + std::strerror(errno));
    if (k == 0) break;
    if (text.size() + static_cast<std::size_t>(k) > max_bytes) {
      throw InputError(path, limit_problem(LimitId::input_bytes, "bytes read so far",
                                               text.size() + static_cast<std::size_t>(k)));
    }
    text.append(buf, static_cast<std::size_t>(k));
  }
  return text;
}

bool parse_finite_double(std::string_view text, double& value) {
  // strtod needs a terminated string; it also accepts "inf"/"nan", rejected by isfinite.
  const std::string copy(text);
  if (copy.empty() || std::isspace(static_cast<unsigned char>(copy.front()))) return false;
  // strtod also reads hex floats ("0x1p3"); input files are decimal only.
  if (copy.find_first_of("xX") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(copy.c_str(), &end);
  return end == copy.c_str() + copy.size() && errno == 0 && std::isfinite(value);
}

bool parse_integer(std::string_view text, long long& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return !text.empty() && ec == std::errc() && ptr == end;
}

}  // namespace rbsim
