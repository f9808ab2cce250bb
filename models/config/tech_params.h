// Technology files of the area and energy model (configs/tech/*.yaml, arch.tech): the
// per-component areas and per-operation energies, strict YAML. No SystemC here: the arch
// parser (arch_params.cpp) reads a tech file with the architecture, also in the fuzz build.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "config/arch_params.h"

namespace rbsim::tlm {

// An error inside a technology file ("FILE:LINE: problem"): it names the tech file's own
// line, so callers that re-anchor an arch error at an override pass it on unchanged.
class TechError : public ArchError {
 public:
  using ArchError::ArchError;
};

// One technology file. Areas and energies are at reference_bits operand bits.
struct TechParams {
  std::string name = "cmos40";
  std::string source;  // where it was read (file or configs/tech/NAME.yaml)
  int reference_bits = 32;
  struct Area {  // um^2
    double adder = 0, multiplier = 0, divider = 0, comparator = 0;
    double register_bit = 0, sram_bit = 0;
  } area_um2;
  struct Energy {  // pJ
    double add = 0, multiply = 0, divide = 0, compare = 0;
    double register_bit = 0, sram_bit = 0, offchip_byte = 0;
  } energy_pj;
};

// configs/tech/*.yaml as they were at build time: {name (file stem), YAML text}.
const std::vector<std::pair<std::string, std::string>>& builtin_tech_configs();
// A built-in name ("cmos40") or a YAML file (a spec with a '/' or ending in .yaml, read
// from the working directory). Strict: unknown keys, missing keys, negative or non-numeric
// values throw TechError "FILE:LINE: problem"; an unknown name or a file that cannot be
// read ArchError "SPEC: problem".
TechParams load_tech(const std::string& spec);
TechParams parse_tech(const std::string& yaml_text, const std::string& source_name);

}  // namespace rbsim::tlm
