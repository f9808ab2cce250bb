// Shared by the libFuzzer targets (fuzz_common.cpp): small resource limits (resource_limits.h),
// so that an input naming a huge net or frame is refused fast instead of timing the
// fuzzer out, set by the one LLVMFuzzerInitialize. Each target's contract: a parser may
// refuse its input only with InputError (or the arch parser's ArchError), and what it
// accepts is valid; anything else escaping is a bug the fuzzer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "golden/patch.h"

namespace rbsim::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A reader returns only valid patches: validate() throwing here is a bug (not caught).
inline void check_valid(const std::vector<RationalPatch>& patches) {
  for (const RationalPatch& p : patches) validate(p);
}

// A target's contract: `parse` (given the input as text) may refuse it only by throwing a
// Refusal; any other exception escapes to the fuzzer, which reports it.
template <class Refusal, class Parse>
int refused_only_by(const std::uint8_t* data, std::size_t size, Parse parse) {
  try {
    parse(as_text(data, size));
  } catch (const Refusal&) {
  }
  return 0;
}

}  // namespace rbsim::fuzz
