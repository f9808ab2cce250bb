#include "scene/input_error.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

namespace rbsim {

InputError::InputError(std::string where, const std::string& problem)
    : std::runtime_error(where + ": " + problem), where_(std::move(where)), problem_(problem) {}

InputError InputError::at(const std::string& file, int line, const std::string& problem) {
  return InputError(line > 0 ? file + ":" + std::to_string(line) : file, problem);
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return text.str();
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
