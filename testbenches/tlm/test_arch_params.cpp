// ArchParams YAML: the shipped configs load, and every kind of bad input is one
// "FILE:LINE: problem" error.
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "config/arch_params.h"

namespace rbsim::tlm {
namespace {

std::string config(const std::string& name) {
  return std::string(RBSIM_SOURCE_DIR) + "/configs/arch/" + name + ".yaml";
}

std::string error_of(const std::string& yaml) {
  try {
    parse_arch_params(yaml, "arch.yaml");
  } catch (const ArchError& e) {
    return e.what();
  }
  return "no error";
}

using Alg = datapath::BisectionAlgorithm;
using UnitKind = datapath::UnitKind;

TEST(ArchParams, BaselineSpellsOutTheDefaults) {
  const ArchParams p = load_arch_params(config("baseline"));
  // Every key is in baseline.yaml and equals the built-in default (the paper's design).
  EXPECT_EQ(to_json(p), to_json(ArchParams{}));
  EXPECT_EQ(p.subdivision.bisecting_unit.datapath.algorithm, Alg::serial);
  EXPECT_EQ(p.subdivision.bisecting_unit.datapath.unit, UnitKind::parallel);
  EXPECT_EQ(p.subdivision.bisecting_unit.datapath.cus, 0);  // resolved to 1 CU
}

TEST(ArchParams, VariantsCoverTable1AndTheClassicOslo) {
  struct Case {
    const char* file;
    Alg algorithm;
    UnitKind unit;
    int cus;
  };
  for (const Case& c : {Case{"serial_serial", Alg::serial, UnitKind::serial, 0},
                        Case{"parallel_serial", Alg::parallel, UnitKind::serial, 0},
                        Case{"parallel_parallel", Alg::parallel, UnitKind::parallel, 0},
                        Case{"classic_oslo", Alg::serial, UnitKind::classic, 0}}) {
    SCOPED_TRACE(c.file);
    const ArchParams p = load_arch_params(config(c.file));
    EXPECT_EQ(p.name, c.file);
    EXPECT_EQ(p.subdivision.bisecting_unit.datapath.algorithm, c.algorithm);
    EXPECT_EQ(p.subdivision.bisecting_unit.datapath.unit, c.unit);
    EXPECT_EQ(p.subdivision.bisecting_unit.datapath.cus, c.cus);
    EXPECT_EQ(to_json(p)["control_point_stack"], to_json(ArchParams{})["control_point_stack"]);
  }
}

TEST(ArchParams, SmallStackSpillsEarly) {
  const ArchParams p = load_arch_params(config("small_stack"));
  EXPECT_EQ(p.control_point_stack.onchip_entries, 2);
  EXPECT_EQ(p.control_point_stack.block_entries, 1);
  EXPECT_EQ(p.path_stack.onchip_entries, 8);
  EXPECT_EQ(p.path_stack.low_watermark, 2);
  EXPECT_EQ(to_json(p)["subdivision"], to_json(ArchParams{})["subdivision"]);
}

TEST(ArchParams, EmptyDocumentIsTheDefault) {
  EXPECT_EQ(to_json(parse_arch_params("", "x.yaml")), to_json(ArchParams{}));
  EXPECT_EQ(to_json(parse_arch_params("# nothing\n", "x.yaml")), to_json(ArchParams{}));
}

TEST(ArchParams, UnknownKeyNamesFileLineAndPath) {
  EXPECT_EQ(error_of("name: x\nhost_interface:\n  bus_bytes: 4\n  bus_byts: 8\n"),
            "arch.yaml:4: unknown key 'host_interface.bus_byts'");
  EXPECT_EQ(error_of("clock_mhz: 20\nclok_mhz: 3\n"), "arch.yaml:2: unknown key 'clok_mhz'");
  // A key given twice is an error, not "the first one wins".
  EXPECT_EQ(error_of("clock_mhz: 20\nclock_mhz: 30\n"), "arch.yaml:2: duplicate key 'clock_mhz'");
  EXPECT_EQ(error_of("path_stack:\n  onchip_entries: 8\n  onchip_entries: 9\n"),
            "arch.yaml:3: duplicate key 'path_stack.onchip_entries'");
  EXPECT_EQ(error_of("subdivision:\n  bisecting_unit:\n    lanes: 4\n    lane: 2\n"),
            "arch.yaml:4: unknown key 'subdivision.bisecting_unit.lane'");
}

TEST(ArchParams, OutOfRangeAndBadValues) {
  EXPECT_EQ(error_of("subdivision:\n  bisecting_unit:\n    lanes: 5\n"),
            "arch.yaml:3: subdivision.bisecting_unit.lanes: 5 out of range [1, 4]");
  EXPECT_EQ(error_of("clock_mhz: -1\n"), "arch.yaml:1: clock_mhz: -1 out of range [0.001, 100000]");
  EXPECT_EQ(error_of("offchip_memory:\n  latency_cycles: ten\n"),
            "arch.yaml:2: offchip_memory.latency_cycles: 'ten' is not a valid number");
  EXPECT_EQ(error_of("path_stack:\n  onchip_entries: 2.5\n"),
            "arch.yaml:2: path_stack.onchip_entries: '2.5' is not a valid number");
  EXPECT_EQ(error_of("subdivision:\n  bisecting_unit:\n    unit: fast\n"),
            "arch.yaml:3: subdivision.bisecting_unit.unit: 'fast' is not one of "
            "serial|parallel|classic");
  EXPECT_EQ(error_of("subdivision:\n  box_unit:\n    pipelined: maybe\n"),
            "arch.yaml:3: subdivision.box_unit.pipelined: 'maybe' is not true or false");
  EXPECT_EQ(error_of("controller: 3\n"), "arch.yaml:1: controller must be a mapping");
  EXPECT_EQ(error_of("- 1\n- 2\n"), "arch.yaml:1: document must be a mapping");
  EXPECT_EQ(error_of("name: x\nintersection_units: 17\n"),
            "arch.yaml:2: intersection_units: 17 out of range [1, 16]");
  EXPECT_EQ(error_of("intersection_units: 0\n"),
            "arch.yaml:1: intersection_units: 0 out of range [1, 16]");
  EXPECT_EQ(parse_arch_params("intersection_units: 16\n", "arch.yaml").intersection_units, 16);
}

TEST(ArchParams, SharedUnitsAndPatchCacheRanges) {
  EXPECT_EQ(error_of("subdivision:\n  box_units: 3\n"),
            "arch.yaml:2: subdivision.box_units: 3 is not one of 1|2|4");
  EXPECT_EQ(error_of("name: x\nsubdivision:\n  ray_box_units: 3\n"),
            "arch.yaml:3: subdivision.ray_box_units: 3 is not one of 1|2|4");
  EXPECT_EQ(error_of("subdivision:\n  box_units: 8\n"),
            "arch.yaml:2: subdivision.box_units: 8 out of range [1, 4]");
  EXPECT_EQ(error_of("subdivision:\n  ray_box_units: 0\n"),
            "arch.yaml:2: subdivision.ray_box_units: 0 out of range [1, 4]");
  EXPECT_EQ(error_of("host_interface:\n  patch_cache_entries: -1\n"),
            "arch.yaml:2: host_interface.patch_cache_entries: -1 out of range [0, 64]");
  EXPECT_EQ(error_of("host_interface:\n  patch_cache_entries: 65\n"),
            "arch.yaml:2: host_interface.patch_cache_entries: 65 out of range [0, 64]");
  const ArchParams p = parse_arch_params(
      "subdivision: {box_units: 2, ray_box_units: 1}\nhost_interface: {patch_cache_entries: 64}\n",
      "arch.yaml");
  EXPECT_EQ(p.subdivision.box_units, 2);
  EXPECT_EQ(p.subdivision.ray_box_units, 1);
  EXPECT_EQ(p.host_interface.patch_cache_entries, 64);
  // The defaults are today's chip: four of each, no cache.
  EXPECT_EQ(ArchParams{}.subdivision.box_units, 4);
  EXPECT_EQ(ArchParams{}.subdivision.ray_box_units, 4);
  EXPECT_EQ(ArchParams{}.host_interface.patch_cache_entries, 0);
}

TEST(ArchParams, YamlSyntaxErrorHasItsLine) {
  const std::string e = error_of("name: x\nhost_interface:\n  bus_bytes: [4\n");
  EXPECT_EQ(e.rfind("arch.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find(":4: "), std::string::npos) << e;
}

TEST(ArchParams, CrossFieldChecks) {
  EXPECT_EQ(error_of("control_point_stack:\n  onchip_entries: 4\n  high_watermark: 5\n"),
            "arch.yaml: control_point_stack: high_watermark 5 exceeds onchip_entries 4");
  EXPECT_EQ(error_of("path_stack:\n  low_watermark: 64\n"),
            "arch.yaml: path_stack: low_watermark 64 must be below high_watermark 64");
  EXPECT_EQ(error_of("path_stack:\n  offchip_base: 0\n"),
            "arch.yaml: control_point_stack and path_stack share one offchip_base");
  // Retired: stack entries take the bytes of arith.format (EntryNumbers::bytes_of).
  EXPECT_EQ(error_of("number_bytes: 4\n"), "arch.yaml:1: unknown key 'number_bytes'");
}

TEST(ArchParams, MissingFileIsAnError) {
  EXPECT_THROW(load_arch_params("/nonexistent/arch.yaml"), ArchError);
}

}  // namespace
}  // namespace rbsim::tlm
