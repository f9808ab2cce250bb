#include "config/tech_params.h"

#include <cmath>
#include <map>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "scene/input_error.h"
#include "scene/settings.h"
#include "scene/yaml_input.h"
#include "config/kept_results.h"

namespace rbsim::tlm {

namespace {

[[noreturn]] void fail_at(const std::string& file, const YAML::Node& at,
                          const std::string& problem) {
  fail_at_as<TechError>(file, at, problem);
}

double read_amount(const YAML::Node& v, const std::string& key, const std::string& file) {
  if (!v.IsScalar()) fail_at(file, v, key + ": expected a number");
  double x = 0;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    fail_at(file, v, key + ": '" + v.Scalar() + "' is not a valid number");
  }
  if (!std::isfinite(x)) fail_at(file, v, key + ": must be finite");
  if (x < 0) fail_at(file, v, key + ": " + v.Scalar() + " is negative");
  return x;
}

// Reads the mapping `node` whose keys must be exactly those of `fields` (each once).
void read_section(const YAML::Node& key_node, const YAML::Node& node, const std::string& section,
                  const std::string& file, const std::vector<std::pair<const char*, double*>>& fields) {
  const std::set<std::string> seen = read_dotted_map<TechError>(
      node, file, section, section,
      [&](const YAML::Node& name, const YAML::Node& value, const std::string& key) {
        double* field = nullptr;
        for (const auto& [n, f] : fields)
          if (name.Scalar() == n) field = f;
        if (field == nullptr) fail_at(file, name, "unknown key '" + key + "'");
        *field = read_amount(value, key, file);
      });
  for (const auto& [n, f] : fields)
    if (!seen.count(n)) fail_at(file, key_node, section + "." + n + ": missing (every number is required)");
}

const std::string* builtin_tech_text(const std::string& name) {
  for (const auto& [n, text] : builtin_tech_configs())
    if (n == name) return &text;
  return nullptr;
}

}  // namespace

TechParams parse_tech(const std::string& yaml_text, const std::string& source_name) {
  const YAML::Node root = load_yaml_as<TechError>(yaml_text, source_name);
  TechParams t;
  t.source = source_name;
  const auto read = [&](const YAML::Node& name, const YAML::Node& v, const std::string& key) {
    if (key == "name") {
      if (!v.IsScalar()) fail_at(source_name, v, "name: expected a string");
      t.name = v.Scalar();
    } else if (key == "reference_bits") {
      const double bits = read_amount(v, key, source_name);
      if (bits < 1 || bits > 256 || bits != std::floor(bits))
        fail_at(source_name, v, "reference_bits: '" + v.Scalar() + "' is not a whole number in 1..256");
      t.reference_bits = static_cast<int>(bits);
    } else if (key == "area_um2") {
      auto& a = t.area_um2;
      read_section(name, v, key, source_name,
                   {{"adder", &a.adder}, {"multiplier", &a.multiplier}, {"divider", &a.divider},
                    {"comparator", &a.comparator}, {"register_bit", &a.register_bit},
                    {"sram_bit", &a.sram_bit}});
    } else if (key == "energy_pj") {
      auto& e = t.energy_pj;
      read_section(name, v, key, source_name,
                   {{"add", &e.add}, {"multiply", &e.multiply}, {"divide", &e.divide},
                    {"compare", &e.compare}, {"register_bit", &e.register_bit},
                    {"sram_bit", &e.sram_bit}, {"offchip_byte", &e.offchip_byte}});
    } else {
      fail_at(source_name, name, "unknown key '" + key + "'");
    }
  };
  const std::set<std::string> seen =
      read_dotted_map<TechError>(root, source_name, "a technology file", "", read);
  for (const char* required : {"name", "reference_bits", "area_um2", "energy_pj"})
    if (!seen.count(required))
      fail_at(source_name, root, std::string(required) + ": missing (every section is required)");
  return t;
}

namespace {

// Every arch parse loads its tech file (arch.tech): parsed once per (source, text), as a
// sweep's planning parses the arch of each point.
TechParams parse_tech_once(const std::string& text, const std::string& source_name) {
  static KeptResults<TechParams> kept(64);
  return kept.get(source_name + '\0' + text, [&] { return parse_tech(text, source_name); });
}

}  // namespace

TechParams load_tech(const std::string& spec) {
  if (!is_file_spec(spec)) {
    if (const std::string* text = builtin_tech_text(spec))
      return parse_tech_once(*text, "configs/tech/" + spec + ".yaml");
    std::string names;
    for (const auto& [n, text] : builtin_tech_configs()) names += (names.empty() ? "" : ", ") + n;
    throw ArchError(spec + ": unknown technology (built in: " + names + "; or a tech YAML file)");
  }
  return parse_tech_once(read_text_file_as<ArchError>(spec), spec);
}

}  // namespace rbsim::tlm
