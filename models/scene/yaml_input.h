// The one way rbsim reads a YAML file (scene, run config, sweep, arch, tech): exactly one
// document, syntax errors as "FILE:LINE: YAML syntax: ...", and aliases expanded no further
// than limit(LimitId::yaml_nodes) (a small file whose aliases nest can name billions of
// nodes). The helpers below are the strict readers' shared checks: a node's line and kind,
// and a map's keys (scalar, each once, each known).
#pragma once

#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"

namespace rbsim {

// 1-based line of a node; 0 for nodes yaml-cpp gave no mark (InputError::at then names
// the file alone).
int yaml_line(const YAML::Node& node);

// A node's kind as errors name it: "nothing", "a scalar", "a list" or "a map".
const char* yaml_kind(const YAML::Node& node);

// "a, b, c": the known keys an unknown-key error lists.
std::string name_list(const std::vector<std::string>& names);

// Checks the keys of the map `map` (WHAT names it in errors): every key a scalar, none
// twice and, unless `known` is empty, each one of `known`. A null node is an empty map
// when `null_is_empty` (`teapot:` alone). Throws InputError "SOURCE:LINE: WHAT: problem":
// "expected a map, got a list", "keys must be names", "duplicate key 'k'",
// "unknown key 'k' (expected a, b)".
void check_map(const YAML::Node& map, const std::string& source, const std::string& what,
               const std::vector<std::string>& known = {}, bool null_is_empty = true);

// Parses `text`; an empty text gives a null node. Throws InputError naming `source`.
YAML::Node load_yaml(const std::string& text, const std::string& source);

// load_yaml for a parser with its own error type (arch, tech): the InputError's text
// rethrown as an `Error`.
template <class Error>
YAML::Node load_yaml_as(const std::string& text, const std::string& source) {
  try {
    return load_yaml(text, source);
  } catch (const InputError& e) {
    throw Error(e.what());
  }
}

// read_text_file (input_error.h) for such a parser: its InputError rethrown as an `Error`.
template <class Error>
std::string read_text_file_as(const std::string& path) {
  try {
    return read_text_file(path);
  } catch (const InputError& e) {
    throw Error(e.what());
  }
}

// InputError::at's "FILE:LINE: problem" at a node, thrown as a parser's own error type.
template <class Error>
[[noreturn]] void fail_at_as(const std::string& source, const YAML::Node& node,
                             const std::string& problem) {
  throw Error(InputError::at(source, yaml_line(node), problem).what());
}

// The key loop of the readers whose keys are dotted paths (arch, tech): checks that `map`
// is a map ("SUBJECT must be a mapping") and that no key repeats ("duplicate key 'PATH'"),
// and calls read(key node, value node, PATH) for each key in order, PATH being
// "PREFIX.key" (or "key" for an empty prefix). Returns the names seen. Errors are
// "FILE:LINE: problem" thrown as `Error`.
template <class Error, class Read>
std::set<std::string> read_dotted_map(const YAML::Node& map, const std::string& source,
                                      const std::string& subject, const std::string& prefix,
                                      Read read) {
  if (!map.IsMap()) fail_at_as<Error>(source, map, subject + " must be a mapping");
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string name = it->first.Scalar();
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    if (!seen.insert(name).second) fail_at_as<Error>(source, it->first, "duplicate key '" + path + "'");
    read(it->first, it->second, path);
  }
  return seen;
}

}  // namespace rbsim
