// Parameters and resources of the bisecting unit (Tables 1 and 2, Figs. 9-12).
#include <cmath>
#include <stdexcept>
#include <string>

#include "datapath/schedule.h"

namespace rbsim::datapath {
namespace {

// Above this the k(k+1)/2 ops per point make the cycle scheduler's quadratic passes slow,
// and no B-spline surface in the paper needs it (cubic = order 4).
constexpr int kMaxOrder = 16;
constexpr int kMaxLatency = 1000;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_latency(int value, const char* name) {
  require(value >= 1 && value <= kMaxLatency,
          std::string(name) + " must be 1.." + std::to_string(kMaxLatency) + " cycles, got " +
              std::to_string(value));
}

}  // namespace

void validate(const DatapathParams& p, int order) {
  require(order >= 2 && order <= kMaxOrder, "order must be 2.." + std::to_string(kMaxOrder) +
                                                ", got " + std::to_string(order));
  require(p.cus >= 0 && p.cus <= order,
          "cus must be 1..order (" + std::to_string(order) + ") or 0 for the algorithm's "
          "default, got " + std::to_string(p.cus));
  require(p.algorithm != BisectionAlgorithm::parallel || p.cus == 0 || p.cus == order,
          "the parallel algorithm (Fig. 9) has exactly order = " + std::to_string(order) +
              " CUs, got cus = " + std::to_string(p.cus));
  require_latency(p.mul_latency, "mul_latency");
  require_latency(p.add_latency, "add_latency");
  require_latency(p.div_latency, "div_latency");
  require_latency(p.cmp_latency, "cmp_latency");
  // 0 is allowed for moves: copies wired straight into the output registers.
  require(p.move_cycles >= 0 && p.move_cycles <= kMaxLatency,
          "move_cycles must be 0.." + std::to_string(kMaxLatency) + ", got " +
              std::to_string(p.move_cycles));
  require(p.lanes >= 1 && p.lanes <= kMaxLanes,
          "lanes must be 1.." + std::to_string(kMaxLanes) + " coordinates per pass, got " +
              std::to_string(p.lanes));
  require(p.coords == 3 || p.coords == 4,
          "coords must be 3 (polynomial: no w lane) or 4, got " + std::to_string(p.coords));
  require(p.register_fields >= 1 && p.register_fields <= 4,
          "register_fields must be 1..4, got " + std::to_string(p.register_fields));
  require(std::isfinite(p.clock_mhz) && p.clock_mhz > 0.0,
          "clock_mhz must be a positive number, got " + std::to_string(p.clock_mhz));
}

DatapathParams resolve(const DatapathParams& p, int order) {
  validate(p, order);
  DatapathParams r = p;
  if (r.cus == 0) r.cus = r.algorithm == BisectionAlgorithm::parallel ? order : 1;
  return r;
}

std::string to_string(BisectionAlgorithm a) { return a == BisectionAlgorithm::serial ? "serial" : "parallel"; }

std::string to_string(UnitKind u) {
  switch (u) {
    case UnitKind::serial: return "serial";
    case UnitKind::parallel: return "parallel";
    case UnitKind::classic: return "classic";
  }
  return "?";
}

std::string to_string(LoadPath l) { return l == LoadPath::through_cu ? "through_cu" : "direct"; }

std::string to_string(Accounting a) { return a == Accounting::paper ? "paper" : "cycles"; }

FuKind fu_of(OpKind k) {
  switch (k) {
    case OpKind::sub:
    case OpKind::add: return FuKind::adder;
    case OpKind::mul: return FuKind::multiplier;
    case OpKind::div: return FuKind::divider;
    case OpKind::cmp: return FuKind::comparator;
    case OpKind::load: return FuKind::port;
  }
  return FuKind::multiplier;
}

std::string to_string(OpKind k) {
  switch (k) {
    case OpKind::sub: return "sub";
    case OpKind::mul: return "mul";
    case OpKind::add: return "add";
    case OpKind::div: return "div";
    case OpKind::cmp: return "cmp";
    case OpKind::load: return "load";
  }
  return "?";
}

std::string to_string(FuKind k) {
  switch (k) {
    case FuKind::multiplier: return "multiplier";
    case FuKind::adder: return "adder";
    case FuKind::divider: return "divider";
    case FuKind::comparator: return "comparator";
    case FuKind::port: return "port";
  }
  return "?";
}

std::vector<CuStage> cu_wiring(const DatapathParams& p) {
  std::vector<CuStage> w;
  // A direct load writes the register field without passing the arithmetic.
  if (p.load_path == LoadPath::direct) w.push_back({FuKind::port, 1});
  // Of the two adders/subtractors, one sits in front of the multipliers (knot
  // differences a, b, c when they are not precomputed) and one after them (R_i's sum).
  w.push_back({FuKind::adder, 1});
  switch (p.unit) {
    case UnitKind::parallel:
      // Fig. 11: T1, T2, c*f_{i-1} in the first rank; T1*R_i, T2*R_{i-1}, (c*f_{i-1})*f_i
      // in the second; then the adder. One update per activation.
      w.push_back({FuKind::multiplier, 3});
      w.push_back({FuKind::multiplier, 3});
      w.push_back({FuKind::adder, 1});
      break;
    case UnitKind::serial:
      // Fig. 12: two multipliers feeding the adder; products cannot chain.
      w.push_back({FuKind::multiplier, 2});
      w.push_back({FuKind::adder, 1});
      break;
    case UnitKind::classic:
      // Table 2, Fig. 5: a*R_i and b*R_{i-1}, their sum, then the division by c.
      w.push_back({FuKind::multiplier, 2});
      w.push_back({FuKind::adder, 1});
      w.push_back({FuKind::divider, 1});
      break;
  }
  return w;
}

std::vector<FuPool> fu_pools(const DatapathParams& r) {
  const auto latency = [&r](FuKind k) {
    switch (k) {
      case FuKind::multiplier: return r.mul_latency;
      case FuKind::adder: return r.add_latency;
      case FuKind::divider: return r.div_latency;
      case FuKind::comparator: return r.cmp_latency;
      case FuKind::port: return r.move_cycles;
    }
    return 1;
  };
  std::vector<FuPool> pools;
  const std::vector<CuStage> wiring = cu_wiring(r);
  for (int cu = 0; cu < r.cus; ++cu) {
    for (int k = 0; k < kFuKinds; ++k) {
      const auto kind = static_cast<FuKind>(k);
      int count = 0;
      for (const CuStage& s : wiring) count += s.kind == kind ? s.count : 0;
      if (count > 0) pools.push_back({kind, cu, count, latency(kind), r.pipelined});
    }
  }
  // The final d_j = R_mu / f_mu needs one divider per bisecting unit, outside the CUs
  // (the modified CUs have none, Table 2); the classic Oslo needs no final division.
  if (!r.postponed_division && r.unit != UnitKind::classic)
    pools.push_back({FuKind::divider, -1, 1, latency(FuKind::divider), r.pipelined});
  if (!r.precomputed_knots)
    pools.push_back({FuKind::comparator, -1, 1, latency(FuKind::comparator), r.pipelined});
  return pools;
}

UnitCounts unit_counts(const DatapathParams& r) {
  UnitCounts c;
  for (const FuPool& pool : fu_pools(r)) {
    switch (pool.kind) {
      case FuKind::multiplier: c.multipliers += pool.count; break;
      case FuKind::adder: c.adders += pool.count; break;
      case FuKind::divider: c.dividers += pool.count; break;
      case FuKind::comparator: c.comparators += pool.count; break;
      case FuKind::port: c.ports += pool.count; break;
    }
  }
  return c;
}

}  // namespace rbsim::datapath
