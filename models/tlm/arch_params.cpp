#include "tlm/arch_params.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "golden/patch.h"

namespace rbsim::tlm {

namespace {

// Reads one YAML mapping, remembering which keys were used so that finish() can reject
// the rest: pbrt's "a parameter nobody read is an error naming the file and line".
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string file, std::string path)
      : node_(node), file_(std::move(file)), path_(std::move(path)) {
    if (!node_.IsMap()) fail(node_, (path_.empty() ? "document" : path_) + " must be a mapping");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& problem) const {
    throw ArchError(file_ + ":" + std::to_string(at.Mark().line + 1) + ": " + problem);
  }

  // Value node of `key`, or an undefined node when absent.
  YAML::Node find(const std::string& key) {
    used_.insert(key);
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
  }

  std::string qualified(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  template <typename T>
  void number(const std::string& key, T& out, T lo, T hi) {
    const YAML::Node v = find(key);
    if (!v.IsDefined()) return;
    if (!v.IsScalar()) fail(v, qualified(key) + ": expected a number");
    T value{};
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      fail(v, qualified(key) + ": '" + v.Scalar() + "' is not a valid number");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) fail(v, qualified(key) + ": must be finite");
    }
    if (value < lo || value > hi) {
      std::ostringstream msg;
      msg << qualified(key) << ": " << value << " out of range [" << lo << ", " << hi << "]";
      fail(v, msg.str());
    }
    out = value;
  }

  void boolean(const std::string& key, bool& out) {
    const YAML::Node v = find(key);
    if (!v.IsDefined()) return;
    try {
      out = v.as<bool>();
    } catch (const YAML::Exception&) {
      fail(v, qualified(key) + ": '" + v.Scalar() + "' is not true or false");
    }
  }

  void text(const std::string& key, std::string& out) {
    const YAML::Node v = find(key);
    if (!v.IsDefined()) return;
    if (!v.IsScalar()) fail(v, qualified(key) + ": expected a string");
    out = v.Scalar();
  }

  template <typename E>
  void choice(const std::string& key, E& out, const std::vector<std::pair<const char*, E>>& table) {
    const YAML::Node v = find(key);
    if (!v.IsDefined()) return;
    std::string names;
    for (const auto& [name, value] : table) {
      if (v.IsScalar() && v.Scalar() == name) {
        out = value;
        return;
      }
      names += names.empty() ? name : std::string("|") + name;
    }
    fail(v, qualified(key) + ": '" + (v.IsScalar() ? v.Scalar() : std::string("?")) +
                "' is not one of " + names);
  }

  // Sub-mapping reader, or nullopt-like empty reader flag when the key is absent.
  bool has(const std::string& key) { return find(key).IsDefined(); }
  MapReader sub(const std::string& key) { return MapReader(find(key), file_, qualified(key)); }

  void finish() const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!used_.count(key)) fail(it->first, "unknown key '" + qualified(key) + "'");
    }
  }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
};

using rbsim::kMaxOrder;
constexpr int kIntMax = std::numeric_limits<int>::max();

template <typename Fn>
void section(MapReader& parent, const std::string& key, Fn&& read) {
  if (!parent.has(key)) return;
  MapReader r = parent.sub(key);
  read(r);
  r.finish();
}

void read_stack(MapReader& r, StackParams& s) {
  r.number("onchip_entries", s.onchip_entries, 1, 1 << 20);
  r.number("block_entries", s.block_entries, 1, 1 << 20);
  r.number("high_watermark", s.high_watermark, 1, 1 << 20);
  r.number("low_watermark", s.low_watermark, 0, 1 << 20);
  r.number("offchip_base", s.offchip_base, std::int64_t{0}, std::int64_t{1} << 40);
}

void read_bisecting_unit(MapReader& r, BisectingUnitParams& b) {
  using namespace datapath;
  DatapathParams& d = b.datapath;
  r.choice<BisectionAlgorithm>("algorithm", d.algorithm,
                      {{"serial", BisectionAlgorithm::serial}, {"parallel", BisectionAlgorithm::parallel}});
  r.choice<UnitKind>("unit", d.unit, {{"serial", UnitKind::serial},
                                      {"parallel", UnitKind::parallel},
                                      {"classic", UnitKind::classic}});
  r.number("cus", d.cus, 0, kMaxOrder);
  r.number("lanes", d.lanes, 1, 4);
  r.number("mul_latency", d.mul_latency, 1, 1000);
  r.number("add_latency", d.add_latency, 1, 1000);
  r.number("div_latency", d.div_latency, 1, 1000);
  r.number("cmp_latency", d.cmp_latency, 1, 1000);
  r.boolean("pipelined", d.pipelined);
  r.boolean("precomputed_knots", d.precomputed_knots);
  r.choice<LoadPath>("load_path", d.load_path,
                     {{"through_cu", LoadPath::through_cu}, {"direct", LoadPath::direct}});
  r.number("move_cycles", d.move_cycles, 0, 1000);
  r.choice<Accounting>("accounting", b.accounting,
                       {{"cycles", Accounting::cycles}, {"paper", Accounting::paper}});
}

nlohmann::json stack_json(const StackParams& s) {
  return {{"onchip_entries", s.onchip_entries}, {"block_entries", s.block_entries},
          {"high_watermark", s.high_watermark}, {"low_watermark", s.low_watermark},
          {"offchip_base", s.offchip_base}};
}

void validate_stack(const StackParams& s, const std::string& name, const ArchParams& p,
                    const std::string& source) {
  auto fail = [&](const std::string& problem) {
    throw ArchError(source + ": " + name + ": " + problem);
  };
  if (s.high_watermark > s.onchip_entries)
    fail("high_watermark " + std::to_string(s.high_watermark) + " exceeds onchip_entries " +
         std::to_string(s.onchip_entries));
  if (s.low_watermark >= s.high_watermark)
    fail("low_watermark " + std::to_string(s.low_watermark) + " must be below high_watermark " +
         std::to_string(s.high_watermark));
  if (s.block_entries > s.high_watermark)
    fail("block_entries " + std::to_string(s.block_entries) + " exceeds high_watermark " +
         std::to_string(s.high_watermark));
  if (s.offchip_base >= p.offchip_memory.size_bytes)
    fail("offchip_base lies outside offchip_memory.size_bytes");
}

}  // namespace

ArchParams parse_arch_params(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ArchError(source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  ArchParams p;
  if (!root.IsDefined() || root.IsNull()) return p;
  MapReader r(root, source_name, "");
  r.text("name", p.name);
  r.number("clock_mhz", p.clock_mhz, 0.001, 100000.0);
  if (const YAML::Node nb = static_cast<const YAML::Node&>(root)["number_bytes"]; nb.IsDefined())
    r.fail(nb, "number_bytes is no longer a key: stack entries take the bytes "
                                 "of arith.format (fp64 8, fp32 4, fixed "
                                 "ceil((int_bits + frac_bits + 1) / 8))");
  r.number("quantum_ns", p.quantum_ns, 0.0, 1e12);
  r.number("intersection_units", p.intersection_units, 1, 16);
  section(r, "host_interface", [&](MapReader& s) {
    s.number("bus_bytes", p.host_interface.bus_bytes, 1, 64);
    s.number("access_cycles", p.host_interface.access_cycles, 1, 1000);
  });
  section(r, "controller", [&](MapReader& s) {
    s.number("state_cycles", p.controller.state_cycles, 0, 1000);
  });
  section(r, "subdivision", [&](MapReader& s) {
    section(s, "bisecting_unit",
            [&](MapReader& b) { read_bisecting_unit(b, p.subdivision.bisecting_unit); });
    section(s, "box_unit", [&](MapReader& b) {
      b.number("divide_cycles", p.subdivision.box_unit.divide_cycles, 1, 1000);
      b.number("compare_cycles", p.subdivision.box_unit.compare_cycles, 0, 1000);
      b.boolean("pipelined", p.subdivision.box_unit.pipelined);
    });
    section(s, "ray_box_unit", [&](MapReader& b) {
      b.number("cycles", p.subdivision.ray_box_unit.cycles, 0, 1000);
    });
    section(s, "sorter", [&](MapReader& b) {
      b.number("cycles_per_compare", p.subdivision.sorter.cycles_per_compare, 0, 1000);
    });
  });
  section(r, "control_point_stack", [&](MapReader& s) { read_stack(s, p.control_point_stack); });
  section(r, "path_stack", [&](MapReader& s) { read_stack(s, p.path_stack); });
  section(r, "offchip_memory", [&](MapReader& s) {
    s.number("size_bytes", p.offchip_memory.size_bytes, std::int64_t{1}, std::int64_t{1} << 40);
    s.number("latency_cycles", p.offchip_memory.latency_cycles, 0, kIntMax);
    s.number("bytes_per_cycle", p.offchip_memory.bytes_per_cycle, 1, 1 << 16);
  });
  r.finish();
  validate(p, source_name);
  return p;
}

ArchParams load_arch_params(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ArchError(file + ":1: cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_arch_params(text.str(), file);
}

void validate(const ArchParams& p, const std::string& source_name) {
  validate_stack(p.control_point_stack, "control_point_stack", p, source_name);
  validate_stack(p.path_stack, "path_stack", p, source_name);
  if (p.control_point_stack.offchip_base == p.path_stack.offchip_base)
    throw ArchError(source_name +
                    ": control_point_stack and path_stack share one offchip_base");
}

nlohmann::json to_json(const ArchParams& p) {
  const datapath::DatapathParams& d = p.subdivision.bisecting_unit.datapath;
  return {
      {"name", p.name},
      {"clock_mhz", p.clock_mhz},
      {"quantum_ns", p.quantum_ns},
      {"intersection_units", p.intersection_units},
      {"host_interface",
       {{"bus_bytes", p.host_interface.bus_bytes},
        {"access_cycles", p.host_interface.access_cycles}}},
      {"controller", {{"state_cycles", p.controller.state_cycles}}},
      {"subdivision",
       {{"bisecting_unit",
         {{"algorithm", datapath::to_string(d.algorithm)},
          {"unit", datapath::to_string(d.unit)},
          {"cus", d.cus},
          {"lanes", d.lanes},
          {"mul_latency", d.mul_latency},
          {"add_latency", d.add_latency},
          {"div_latency", d.div_latency},
          {"cmp_latency", d.cmp_latency},
          {"pipelined", d.pipelined},
          {"precomputed_knots", d.precomputed_knots},
          {"load_path", datapath::to_string(d.load_path)},
          {"move_cycles", d.move_cycles},
          {"accounting", datapath::to_string(p.subdivision.bisecting_unit.accounting)}}},
        {"box_unit",
         {{"divide_cycles", p.subdivision.box_unit.divide_cycles},
          {"compare_cycles", p.subdivision.box_unit.compare_cycles},
          {"pipelined", p.subdivision.box_unit.pipelined}}},
        {"ray_box_unit", {{"cycles", p.subdivision.ray_box_unit.cycles}}},
        {"sorter", {{"cycles_per_compare", p.subdivision.sorter.cycles_per_compare}}}}},
      {"control_point_stack", stack_json(p.control_point_stack)},
      {"path_stack", stack_json(p.path_stack)},
      {"offchip_memory",
       {{"size_bytes", p.offchip_memory.size_bytes},
        {"latency_cycles", p.offchip_memory.latency_cycles},
        {"bytes_per_cycle", p.offchip_memory.bytes_per_cycle}}},
  };
}

}  // namespace rbsim::tlm
