// The one error type of the input side: a malformed scene, ray file or setting. Its
// message is "WHERE: problem", WHERE being "FILE:LINE" (1-based line), "FILE" when no
// line applies, or the offending command-line argument ("--set intersect.hit=foo").
// Commands print it as `rbsim: error: <what()>` and exit with kExitBadInput (2).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rbsim {

class InputError : public std::runtime_error {
 public:
  InputError(std::string where, const std::string& problem);
  // "FILE:LINE: problem"; line <= 0 gives "FILE: problem".
  static InputError at(const std::string& file, int line, const std::string& problem);

  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string where_;
  std::string problem_;
};

// Reads a whole input file; throws InputError(path, problem) when it cannot, when it is a
// folder, or when it is larger than limit(LimitId::input_bytes) (checked before reading a
// regular file; a pipe or device is cut off at the limit).
std::string read_text_file(const std::string& path);

// Every path read_text_file has read in this process (outputs must not replace them).
std::vector<std::string> input_files_read();

// `text` with control characters and bytes that are not UTF-8 shown as \xNN, so that an
// error line quoting a binary file stays one readable line.
std::string printable(std::string_view text);

// Strict number parsing shared by every input file: the whole text must be one finite
// decimal number ("1e-3", "-2", "0.5"); no leading blanks, no trailing characters, no
// hex, no inf/nan.
bool parse_finite_double(std::string_view text, double& value);
// Whole-text integer ("12"; not "12x", "1.5", " 12", "").
bool parse_integer(std::string_view text, long long& value);

}  // namespace rbsim
