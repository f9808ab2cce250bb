// One table of an enumeration's names, read both ways: to_string writes a value's name and
// the parsers (settings, layout files) read it back, so a name is stated once.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace rbsim {

template <class E>
struct EnumName {
  const char* name;
  E value;
};

// The name of `value` in `names`, "?" when the table lacks it.
template <class E, std::size_t N>
constexpr const char* name_of(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& n : names) {
    if (n.value == value) return n.name;
  }
  return "?";
}

// The value named `name`, nothing when no entry has that name.
template <class E, std::size_t N>
std::optional<E> value_of(const EnumName<E> (&names)[N], std::string_view name) {
  for (const EnumName<E>& n : names) {
    if (name == n.name) return n.value;
  }
  return std::nullopt;
}

}  // namespace rbsim
