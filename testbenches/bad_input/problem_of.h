// What an in-process bad-input test compares: the InputError a call throws.
#pragma once

#include <functional>
#include <string>

#include "scene/input_error.h"

namespace rbsim::bad_input {

// The error's text ("WHERE: problem"), or "(no error)" when `f` returns.
inline std::string problem_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace rbsim::bad_input
