// The one way rbsim reads a YAML file (scene, run config, arch): exactly one document,
// syntax errors as "FILE:LINE: YAML syntax: ...", and aliases expanded no further than
// limit(LimitId::yaml_nodes) (a small file whose aliases nest can name billions of nodes).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"

namespace rbsim {

// 1-based line of a node; 0 for nodes yaml-cpp gave no mark.
int yaml_line(const YAML::Node& node);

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

}  // namespace rbsim
