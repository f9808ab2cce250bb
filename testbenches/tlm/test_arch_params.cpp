// ArchParams YAML: the shipped configs load, and every kind of bad input is one
// "FILE:LINE: problem" error.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
  const std::string per_unit = "a subdivision unit of its own has 1, 2 or 4 (1..4P only in a pool with "
                               "unit_sharing shared): ";
  EXPECT_EQ(error_of("subdivision:\n  box_units: 3\n"), "arch.yaml:2: " + per_unit + "subdivision.box_units 3");
  EXPECT_EQ(error_of("name: x\nsubdivision:\n  ray_box_units: 3\n"),
            "arch.yaml:3: " + per_unit + "subdivision.ray_box_units 3");
  EXPECT_EQ(error_of("subdivision:\n  box_units: 8\n"), "arch.yaml:2: " + per_unit + "subdivision.box_units 8");
  EXPECT_EQ(error_of("subdivision:\n  ray_box_units: 0\n"),
            "arch.yaml:2: subdivision.ray_box_units: 0 out of range [1, 64]");
  // A pool sharing its units: 1..4P, checked at the key's line whatever the keys' order.
  EXPECT_EQ(error_of("subdivision:\n  box_units: 9\n  structure: pool\n  pes: 2\n  unit_sharing: shared\n"),
            "arch.yaml:2: a pool sharing its units has at most 4 x subdivision.pes (8): subdivision.box_units 9");
  EXPECT_EQ(error_of("subdivision: {structure: pool, pes: 16, unit_sharing: shared, ray_box_units: 65}\n"),
            "arch.yaml:1: subdivision.ray_box_units: 65 out of range [1, 64]");
  EXPECT_EQ(error_of("subdivision:\n  arbiter_latency: -1\n"),
            "arch.yaml:2: subdivision.arbiter_latency: -1 out of range [0, 1000]");
  EXPECT_EQ(error_of("subdivision:\n  unit_sharing: pooled\n"),
            "arch.yaml:2: subdivision.unit_sharing: 'pooled' is not one of per_pe|shared");
  const ArchParams shared = parse_arch_params(
      "subdivision: {structure: pool, pes: 8, unit_sharing: shared, box_units: 32, ray_box_units: 3}\n",
      "arch.yaml");
  EXPECT_EQ(shared.subdivision.box_units, 32);
  EXPECT_EQ(shared.subdivision.ray_box_units, 3);
  EXPECT_EQ(ArchParams{}.subdivision.unit_sharing, UnitSharing::per_pe) << "the pool as it was";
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

TEST(ArchParams, StackEmptyPop) {
  EXPECT_EQ(error_of("name: x\ncontrol_point_stack:\n  empty_pop: skip\n"),
            "arch.yaml:3: control_point_stack.empty_pop: 'skip' is not one of fill|drop");
  EXPECT_EQ(error_of("path_stack: {empty_pop: [drop]}\n"),
            "arch.yaml:1: path_stack.empty_pop: '?' is not one of fill|drop");
  const ArchParams p = parse_arch_params("control_point_stack: {empty_pop: drop}\n", "arch.yaml");
  EXPECT_EQ(p.control_point_stack.empty_pop, EmptyPop::drop);
  EXPECT_EQ(p.path_stack.empty_pop, EmptyPop::fill);  // the default: today's chip
  EXPECT_EQ(to_json(p)["control_point_stack"]["empty_pop"], "drop");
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

// Each variant is `base: baseline` and what differs, under 15 lines; resolved, it differs
// from the baseline in exactly those keys (the values the full files had).
TEST(ArchParams, VariantsAreTheBaselinePlusTheirDifferences) {
  struct Case {
    const char* file;
    std::vector<std::pair<std::string, nlohmann::json>> differences;  // JSON pointer, value
  };
  const std::string bu = "/subdivision/bisecting_unit/";
  const Case cases[] = {
      {"classic_oslo", {{"/name", "classic_oslo"}, {bu + "unit", "classic"}}},
      {"parallel_parallel", {{"/name", "parallel_parallel"}, {bu + "algorithm", "parallel"}}},
      {"parallel_serial",
       {{"/name", "parallel_serial"}, {bu + "algorithm", "parallel"}, {bu + "unit", "serial"}}},
      {"serial_serial", {{"/name", "serial_serial"}, {bu + "unit", "serial"}}},
      {"small_stack",
       {{"/name", "small_stack"},
        {"/control_point_stack/onchip_entries", 2},
        {"/control_point_stack/block_entries", 1},
        {"/control_point_stack/high_watermark", 2},
        {"/path_stack/onchip_entries", 8},
        {"/path_stack/block_entries", 4},
        {"/path_stack/high_watermark", 8},
        {"/path_stack/low_watermark", 2}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    std::ifstream in(config(c.file));
    std::string line, text;
    int lines = 0;
    while (std::getline(in, line)) {
      text += line + "\n";
      ++lines;
    }
    EXPECT_LT(lines, 15);
    EXPECT_NE(text.find("\nbase: baseline\n"), std::string::npos);
    nlohmann::json expected = to_json(ArchParams{});
    for (const auto& [pointer, value] : c.differences) {
      ASSERT_TRUE(expected.contains(nlohmann::json::json_pointer(pointer))) << pointer;
      expected[nlohmann::json::json_pointer(pointer)] = value;
    }
    EXPECT_EQ(to_json(load_arch_params(config(c.file))), expected);
  }
}

// A scratch folder of arch files for a base: test (one per test: ctest runs them at once).
class ArchFiles {
 public:
  explicit ArchFiles(const std::string& test)
      : dir_(std::filesystem::path(RBSIM_BINARY_DIR) / ("arch_base_" + test)) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "sub");
  }
  ~ArchFiles() { std::filesystem::remove_all(dir_); }
  ArchFiles(const ArchFiles&) = delete;
  ArchFiles& operator=(const ArchFiles&) = delete;
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return path(name);
  }
  std::string path(const std::string& name) const {
    return std::filesystem::weakly_canonical(dir_ / name).string();
  }
  std::string error_of(const std::string& name) const {
    try {
      load_arch_params(path(name));
    } catch (const ArchError& e) {
      return e.what();
    }
    return "no error";
  }

 private:
  std::filesystem::path dir_;
};

TEST(ArchParams, BaseChainOverridesKeyByKey) {
  const ArchFiles files("chain");
  // a.yaml -> sub/b.yaml (relative to a's folder) -> built-in small_stack -> baseline.
  files.write("a.yaml", "clock_mhz: 30\nbase: sub/b.yaml\npath_stack: {low_watermark: 1}\n");
  files.write("sub/b.yaml", "base: small_stack\nquantum_ns: 5\nclock_mhz: 10\n");
  const ArchParams a = load_arch_params(files.path("a.yaml"));
  const ArchParams small = load_arch_params(config("small_stack"));
  EXPECT_EQ(a.name, "small_stack");
  EXPECT_EQ(a.clock_mhz, 30.0);  // a's own key wins over b's
  EXPECT_EQ(a.quantum_ns, 5.0);  // b's
  EXPECT_EQ(a.path_stack.low_watermark, 1);  // one key of a section; its others stay
  EXPECT_EQ(a.path_stack.onchip_entries, small.path_stack.onchip_entries);
  EXPECT_EQ(to_json(a)["control_point_stack"], to_json(small)["control_point_stack"]);
  // The baseline's own keys came through the chain; `base` is not a key of the result.
  EXPECT_EQ(to_json(a)["subdivision"], to_json(ArchParams{})["subdivision"]);
  EXPECT_FALSE(to_json(a).contains("base"));
  // A base's bad key names the base's own file and line.
  files.write("bad.yaml", "name: x\nbase: sub/worse.yaml\n");
  files.write("sub/worse.yaml", "name: y\nclok_mhz: 3\n");
  EXPECT_EQ(files.error_of("bad.yaml"), files.path("sub/worse.yaml") + ":2: unknown key 'clok_mhz'");
  // Cross-key checks are the result's: a base may break one its child mends.
  files.write("mend.yaml", "base: sub/half.yaml\npath_stack: {high_watermark: 32}\n");
  files.write("sub/half.yaml", "path_stack: {onchip_entries: 32}\n");
  EXPECT_EQ(load_arch_params(files.path("mend.yaml")).path_stack.onchip_entries, 32);
}

TEST(ArchParams, UnknownOrUnreadableBaseIsAnErrorAtItsLine) {
  EXPECT_EQ(error_of("clock_mhz: 20\nbase: nosuch\n"),
            "arch.yaml:2: base: unknown architecture 'nosuch' (built in: baseline, classic_oslo, "
            "parallel_parallel, parallel_serial, serial_serial, small_stack; or an arch YAML "
            "file)");
  EXPECT_EQ(error_of("base: [baseline]\n"),
            "arch.yaml:1: base: expected a built-in architecture name or an arch YAML file");
  const std::string missing = error_of("name: x\nbase: /nonexistent/arch.yaml\n");
  EXPECT_EQ(missing.rfind("arch.yaml:2: base: /nonexistent/arch.yaml: ", 0), 0u) << missing;
  EXPECT_EQ(error_of("base: baseline\nbase: small_stack\n"), "arch.yaml:2: duplicate key 'base'");
  // Only the document's top level has a base.
  EXPECT_EQ(error_of("path_stack:\n  base: baseline\n"), "arch.yaml:2: unknown key 'path_stack.base'");
}

TEST(ArchParams, BaseCycleIsAnErrorNamingTheChain) {
  const ArchFiles files("cycle");
  files.write("self.yaml", "name: x\nbase: self.yaml\n");
  EXPECT_EQ(files.error_of("self.yaml"), files.path("self.yaml") + ":2: base cycle: " +
                                             files.path("self.yaml") + " -> " +
                                             files.path("self.yaml"));
  files.write("a.yaml", "base: sub/b.yaml\n");
  files.write("sub/b.yaml", "base: ../a.yaml\n");
  EXPECT_EQ(files.error_of("a.yaml"), files.path("sub/b.yaml") + ":1: base cycle: " +
                                          files.path("a.yaml") + " -> " + files.path("sub/b.yaml") +
                                          " -> " + files.path("a.yaml"));
}

TEST(ArchParams, MissingFileIsAnError) {
  EXPECT_THROW(load_arch_params("/nonexistent/arch.yaml"), ArchError);
}

// Issue 22: the PE-structure keys are read strictly, default to today's chip (stages), and
// a bad value is an error at its line.
TEST(ArchParams, SubdivisionStructureKeys) {
  const ArchParams d;
  EXPECT_EQ(d.subdivision.structure, SubdivisionStructure::stages);
  EXPECT_EQ(to_json(d)["subdivision"]["structure"], "stages");
  EXPECT_EQ(to_json(d)["subdivision"]["pool_order"], "nearest");
  const ArchParams p = parse_arch_params(
      "subdivision:\n  pes: 8\n  pool_order: depth_first\n  pool_queue_entries: 32\n", "a.yaml");
  EXPECT_EQ(p.subdivision.pes, 8);
  EXPECT_EQ(p.subdivision.pool_order, PoolOrder::depth_first);
  EXPECT_EQ(p.subdivision.pool_queue_entries, 32);
  // The choice round-trips.
  const ArchParams pool =
      parse_arch_params("subdivision:\n  structure: pool\n", "a.yaml", /*cross_checks=*/false);
  EXPECT_EQ(pool.subdivision.structure, SubdivisionStructure::pool);
  EXPECT_EQ(to_json(parse_arch_params(arch_yaml(pool), "r.yaml", false)), to_json(pool));
  const ArchParams tree = parse_arch_params("subdivision:\n  structure: tree\n  tree_levels: 3\n",
                                            "a.yaml", /*cross_checks=*/false);
  EXPECT_EQ(tree.subdivision.structure, SubdivisionStructure::tree);
  EXPECT_EQ(tree.subdivision.tree_levels, 3);
  EXPECT_EQ(to_json(parse_arch_params(arch_yaml(tree), "r.yaml", false)), to_json(tree));
  EXPECT_EQ(error_of("subdivision:\n  structure: trie\n"),
            "arch.yaml:2: subdivision.structure: 'trie' is not one of stages|tree|pool");
  EXPECT_EQ(error_of("subdivision:\n  tree_levels: 0\n"),
            "arch.yaml:2: subdivision.tree_levels: 0 out of range [1, 4]");
  EXPECT_EQ(error_of("subdivision:\n  structure: tree\n  tree_levels: 5\n"),
            "arch.yaml:3: subdivision.tree_levels: 5 out of range [1, 4]");
  EXPECT_EQ(error_of("subdivision:\n  tree_level: 2\n"),
            "arch.yaml:2: unknown key 'subdivision.tree_level'");
  EXPECT_EQ(error_of("subdivision:\n  pes: 0\n"),
            "arch.yaml:2: subdivision.pes: 0 out of range [1, 16]");
  EXPECT_EQ(error_of("subdivision:\n  pes: 17\n"),
            "arch.yaml:2: subdivision.pes: 17 out of range [1, 16]");
  EXPECT_EQ(error_of("subdivision:\n  pool_order: farthest\n"),
            "arch.yaml:2: subdivision.pool_order: 'farthest' is not one of nearest|depth_first");
  EXPECT_EQ(error_of("subdivision:\n  pool_queue_entries: 3\n"),
            "arch.yaml:2: subdivision.pool_queue_entries: 3 out of range [4, 1048576]");
  EXPECT_EQ(error_of("subdivision:\n  pool_entries: 8\n"),
            "arch.yaml:2: unknown key 'subdivision.pool_entries'");
}

}  // namespace
}  // namespace rbsim::tlm
