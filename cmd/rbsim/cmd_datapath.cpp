// `rbsim datapath`: schedules the bisecting unit's operations (Tables 1 and 2) for one
// configuration and prints one JSON object: resources, the paper's steps per new control
// point, real cycles, the Table 2 time estimate, utilization, a bisection's timing and
// the fully resolved parameters (so the output reproduces its own run).
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "datapath/schedule.h"

namespace rbsim::cmd {
namespace {

namespace dp = rbsim::datapath;

const std::map<std::string, dp::BisectionAlgorithm> kAlgorithms{{"serial", dp::BisectionAlgorithm::serial},
                                                         {"parallel", dp::BisectionAlgorithm::parallel}};
const std::map<std::string, dp::UnitKind> kUnits{{"serial", dp::UnitKind::serial},
                                                 {"parallel", dp::UnitKind::parallel},
                                                 {"classic", dp::UnitKind::classic}};
const std::map<std::string, dp::LoadPath> kLoads{{"through_cu", dp::LoadPath::through_cu},
                                                 {"direct", dp::LoadPath::direct}};
const std::map<std::string, dp::Accounting> kAccountings{{"paper", dp::Accounting::paper},
                                                         {"cycles", dp::Accounting::cycles}};

struct DatapathOptions {
  dp::DatapathParams params;
  int order = 4;
  std::string algorithm = "serial";
  std::string unit = "parallel";  // the paper's choice: one parallel CU (Table 1)
  std::string load = "through_cu";
  std::string accounting = "cycles";
  long new_points = -1;  // -1: 2k, the new points of one Bézier-span bisection
  long copied_points = 0;
};

nlohmann::json utilization_json(const dp::Schedule& s) {
  nlohmann::json by_kind = nlohmann::json::object();
  for (int k = 0; k < dp::kFuKinds; ++k) {
    const double u = s.utilization_by_kind[static_cast<std::size_t>(k)];
    if (u >= 0.0) by_kind[dp::to_string(static_cast<dp::FuKind>(k))] = u;
  }
  return by_kind;
}

nlohmann::json params_json(const dp::DatapathParams& p, int order) {
  return {{"order", order},
          {"algorithm", dp::to_string(p.algorithm)},
          {"unit", dp::to_string(p.unit)},
          {"cus", p.cus},
          {"lanes", p.lanes},
          {"mul_latency", p.mul_latency},
          {"add_latency", p.add_latency},
          {"div_latency", p.div_latency},
          {"cmp_latency", p.cmp_latency},
          {"move_cycles", p.move_cycles},
          {"pipelined", p.pipelined},
          {"clock_mhz", p.clock_mhz},
          {"postponed_division", p.postponed_division},
          {"precomputed_knots", p.precomputed_knots},
          {"load", dp::to_string(p.load_path)},
          {"register_fields", p.register_fields}};
}

int run_datapath(DatapathOptions o) {
  o.params.algorithm = kAlgorithms.at(o.algorithm);
  o.params.unit = kUnits.at(o.unit);
  o.params.load_path = kLoads.at(o.load);
  const dp::Accounting accounting = kAccountings.at(o.accounting);
  dp::DatapathSchedule d;
  dp::BisectionTiming bis;
  try {
    d = dp::schedule_control_point(o.params, o.order);
    if (o.new_points < -1) throw std::invalid_argument("--new-points must be >= 0");
    const long new_points = o.new_points < 0 ? 2L * o.order : o.new_points;
    bis = dp::time_bisection(o.params, o.order, new_points, o.copied_points);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rbsim datapath: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const dp::Schedule& chosen = accounting == dp::Accounting::paper ? d.paper : d.cycles;
  nlohmann::json ops = nlohmann::json::object();
  for (const auto& [kind, count] : d.op_counts) ops[kind] = count;
  const nlohmann::json out = {
      {"params", params_json(d.params, o.order)},
      {"multipliers", d.units.multipliers},
      {"adders", d.units.adders},
      {"dividers", d.units.dividers},
      {"comparators", d.units.comparators},
      {"load_ports", d.units.ports},
      {"steps_per_control_point", d.paper.length},
      {"multiplier_steps_product", static_cast<long>(d.units.multipliers) * d.paper.length},
      {"cycles_per_control_point", d.cycles.length},
      {"paper_steps_in_cycles", d.paper_time.cycles},
      {"time_estimate", dp::to_string(d.time_per_update)},
      {"time_estimate_per_control_point", dp::to_string(d.paper_time, true)},
      {"accounting", dp::to_string(accounting)},
      {"utilization", chosen.utilization},
      {"utilization_by_kind", utilization_json(chosen)},
      {"paper", {{"steps", d.paper.length},
                 {"utilization", d.paper.utilization},
                 {"utilization_by_kind", utilization_json(d.paper)}}},
      {"cycles", {{"cycles", d.cycles.length},
                  {"utilization", d.cycles.utilization},
                  {"utilization_by_kind", utilization_json(d.cycles)}}},
      {"ops_per_control_point", ops},
      {"bisection", {{"new_points", bis.new_points},
                     {"copied_points", bis.copied_points},
                     {"paper_steps", bis.paper_steps},
                     {"compute_cycles", bis.compute_cycles},
                     {"copy_cycles", bis.copy_cycles},
                     {"cycles", bis.cycles},
                     {"microseconds", bis.microseconds},
                     {"utilization", bis.utilization}}}};
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

}  // namespace

void add_datapath_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<DatapathOptions>();
  dp::DatapathParams& p = options->params;
  CLI::App* sub = app.add_subcommand(
      "datapath", "schedule the bisecting unit (paper Tables 1 and 2) and print JSON");
  // Names checked by CLI11 (one clear "not in {...}" error, exit 2), mapped in the
  // callback.
  const auto choice = [sub](const char* flag, std::string& value, const char* help,
                            const auto& names) {
    std::vector<std::string> keys;
    for (const auto& entry : names) keys.push_back(entry.first);
    sub->add_option(flag, value, help)->check(CLI::IsMember(keys))->capture_default_str();
  };
  choice("--algorithm", options->algorithm, "serial (Fig. 10) | parallel (Fig. 9, k CUs)", kAlgorithms);
  choice("--unit", options->unit, "CU: serial (Fig. 12) | parallel (Fig. 11) | classic (Oslo)", kUnits);
  choice("--load", options->load, "round-0 load path: through_cu | direct", kLoads);
  choice("--accounting", options->accounting, "accounting of the top-level utilization: paper | cycles",
         kAccountings);
  sub->add_option("--order", options->order, "B-spline order k (2..16)")->capture_default_str();
  sub->add_option("--cus", p.cus, "computational units (0 = 1 serial, k parallel)")
      ->capture_default_str();
  sub->add_option("--lanes", p.lanes, "coordinates of R per unit pass (1..4)")->capture_default_str();
  sub->add_option("--mul-latency", p.mul_latency, "multiplier latency, cycles")->capture_default_str();
  sub->add_option("--add-latency", p.add_latency, "adder latency, cycles")->capture_default_str();
  sub->add_option("--div-latency", p.div_latency, "divider latency, cycles")->capture_default_str();
  sub->add_option("--cmp-latency", p.cmp_latency, "comparator latency, cycles")->capture_default_str();
  sub->add_option("--move-cycles", p.move_cycles, "register move (copy, direct load), cycles")
      ->capture_default_str();
  sub->add_option("--pipelined", p.pipelined, "units accept an op every cycle (true|false)")
      ->capture_default_str();
  sub->add_option("--clock-mhz", p.clock_mhz, "clock frequency, MHz")->capture_default_str();
  sub->add_option("--postponed-division", p.postponed_division,
                  "skip d_j = R_mu / f_mu, carry f (Fig. 6 (*)) (true|false)")
      ->capture_default_str();
  sub->add_option("--precomputed-knots", p.precomputed_knots,
                  "knot differences from a table, else on the adders (true|false)")
      ->capture_default_str();
  sub->add_option("--register-fields", p.register_fields,
                  "register fields of k slots that consecutive points alternate (1..4)")
      ->capture_default_str();
  sub->add_option("--new-points", options->new_points,
                  "new control points of the timed bisection (default 2k)");
  sub->add_option("--copied-points", options->copied_points,
                  "copied control points of the timed bisection")
      ->capture_default_str();
  sub->callback([options, &run] { run = [options] { return run_datapath(*options); }; });
}

}  // namespace rbsim::cmd
