#include "tlm/stacks/control_point_stack.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace rbsim::tlm {

namespace {

constexpr std::size_t kHeaderBytes = 10;
constexpr int kFactorsBit = 0x8000;

std::size_t entry_size(int order_u, int order_v, int count_u, int count_v, bool with_factors,
                       const EntryNumbers& numbers) {
  const auto points = static_cast<std::size_t>(count_u) * static_cast<std::size_t>(count_v);
  const auto knots = static_cast<std::size_t>(count_u + order_u + count_v + order_v);
  return kHeaderBytes + knots * kCpKnotBytes +
         (4 * points + (with_factors ? points : 0)) * static_cast<std::size_t>(numbers.bytes());
}

class Writer {
 public:
  Writer(std::uint8_t* at, const EntryNumbers& numbers)
      : at_(at), numbers_(numbers), fp64_(numbers.format.format == NumberFormat::fp64) {}
  void u16(int v) {
    const auto x = static_cast<std::uint16_t>(v);
    std::memcpy(at_, &x, sizeof x);
    at_ += sizeof x;
  }
  void knot(double v) {
    std::memcpy(at_, &v, kCpKnotBytes);
    at_ += kCpKnotBytes;
  }
  // fp64 inline: an entry is ~100 numbers, each an out-of-line codec call otherwise.
  void number(double v) {
    if (fp64_) {
      std::memcpy(at_, &v, 8);
      at_ += 8;
    } else {
      at_ = numbers_.encode(v, at_);
    }
  }
  std::uint8_t* at() const { return at_; }

 private:
  std::uint8_t* at_;
  const EntryNumbers& numbers_;
  bool fp64_;
};

class Reader {
 public:
  Reader(const std::uint8_t* at, const EntryNumbers& numbers)
      : at_(at), numbers_(numbers), fp64_(numbers.format.format == NumberFormat::fp64) {}
  int u16() {
    std::uint16_t x;
    std::memcpy(&x, at_, sizeof x);
    at_ += sizeof x;
    return x;
  }
  double knot() {
    double v;
    std::memcpy(&v, at_, kCpKnotBytes);
    at_ += kCpKnotBytes;
    return v;
  }
  double number() {
    if (fp64_) {
      double v;
      std::memcpy(&v, at_, 8);
      at_ += 8;
      return v;
    }
    const double v = numbers_.decode(at_);
    at_ += numbers_.bytes();
    return v;
  }

 private:
  const std::uint8_t* at_;
  const EntryNumbers& numbers_;
  bool fp64_;
};

}  // namespace

std::size_t cp_entry_bytes(const RationalPatch& root, bool with_factors,
                           const ArithFormat& format) {
  return entry_size(root.order_u, root.order_v, root.count_u, root.count_v, with_factors,
                    EntryNumbers{format});
}

void check_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                    const ArithFormat& format, std::size_t entry_bytes) {
  const EntryNumbers numbers{format};
  const std::size_t need = entry_size(patch.order_u, patch.order_v, patch.count_u,
                                      patch.count_v, with_factors, numbers);
  if (need > entry_bytes)
    throw std::logic_error("control point stack: subpatch of " + std::to_string(need) +
                           " bytes exceeds the entry size " + std::to_string(entry_bytes));
  if (depth < 0 || depth >= kFactorsBit)
    throw std::logic_error("control point stack: depth " + std::to_string(depth) +
                           " does not fit the 15-bit field");
}

void encode_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                     const ArithFormat& format, std::size_t entry_bytes, std::uint8_t* entry) {
  const EntryNumbers numbers{format};
  Writer w(entry, numbers);
  w.u16(patch.order_u);
  w.u16(patch.order_v);
  w.u16(patch.count_u);
  w.u16(patch.count_v);
  const bool has_factors = with_factors && !patch.factors.empty();
  w.u16(depth | (has_factors ? kFactorsBit : 0));
  for (double k : patch.knots_u) w.knot(k);
  for (double k : patch.knots_v) w.knot(k);
  for (const HPoint& p : patch.points) {
    w.number(p.x);
    w.number(p.y);
    w.number(p.z);
    w.number(p.w);
  }
  if (has_factors)
    for (int i = 0; i < patch.count_u; ++i)
      for (int j = 0; j < patch.count_v; ++j) w.number(patch.factor(i, j));
  std::memset(w.at(), 0, static_cast<std::size_t>(entry + entry_bytes - w.at()));
}

void encode_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                     const ArithFormat& format, std::size_t entry_bytes,
                     std::vector<std::uint8_t>& entry) {
  check_cp_entry(patch, depth, with_factors, format, entry_bytes);
  entry.resize(entry_bytes);
  encode_cp_entry(patch, depth, with_factors, format, entry_bytes, entry.data());
}

int decode_cp_entry(const std::uint8_t* entry, bool with_factors, const ArithFormat& format,
                    RationalPatch& patch) {
  const EntryNumbers numbers{format};
  Reader r(entry, numbers);
  patch.order_u = r.u16();
  patch.order_v = r.u16();
  patch.count_u = r.u16();
  patch.count_v = r.u16();
  const int depth_field = r.u16();
  const int depth = depth_field & ~kFactorsBit;
  patch.knots_u.resize(static_cast<std::size_t>(patch.count_u + patch.order_u));
  patch.knots_v.resize(static_cast<std::size_t>(patch.count_v + patch.order_v));
  for (double& k : patch.knots_u) k = r.knot();
  for (double& k : patch.knots_v) k = r.knot();
  patch.points.resize(static_cast<std::size_t>(patch.count_u) *
                      static_cast<std::size_t>(patch.count_v));
  for (HPoint& p : patch.points) {
    p.x = r.number();
    p.y = r.number();
    p.z = r.number();
    p.w = r.number();
  }
  patch.factors.clear();
  if (with_factors && (depth_field & kFactorsBit)) {
    patch.factors.resize(patch.points.size());
    for (double& f : patch.factors) f = r.number();
  }
  return depth;
}

bool cp_entry_holds(const std::uint8_t* entry, bool with_factors, const ArithFormat& format,
                    const RationalPatch& value) {
  const EntryNumbers numbers{format};
  Reader r(entry, numbers);
  if (r.u16() != value.order_u || r.u16() != value.order_v || r.u16() != value.count_u ||
      r.u16() != value.count_v)
    return false;
  const int depth_field = r.u16();  // read even without factors: the knots follow it
  const bool factors = with_factors && (depth_field & kFactorsBit) != 0;
  if (factors != !value.factors.empty() ||
      value.knots_u.size() != static_cast<std::size_t>(value.count_u + value.order_u) ||
      value.knots_v.size() != static_cast<std::size_t>(value.count_v + value.order_v) ||
      value.points.size() !=
          static_cast<std::size_t>(value.count_u) * static_cast<std::size_t>(value.count_v) ||
      (factors && value.factors.size() != value.points.size()))
    return false;
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (double k : value.knots_u)
    if (!same(r.knot(), k)) return false;
  for (double k : value.knots_v)
    if (!same(r.knot(), k)) return false;
  for (const HPoint& p : value.points) {
    if (!same(r.number(), p.x) || !same(r.number(), p.y) || !same(r.number(), p.z) ||
        !same(r.number(), p.w))
      return false;
  }
  if (factors)
    for (double f : value.factors)
      if (!same(r.number(), f)) return false;
  return true;
}

RationalPatch cp_entry_value(const RationalPatch& patch, bool with_factors,
                             const ArithFormat& format) {
  const EntryNumbers numbers{format};
  RationalPatch out = patch;
  for (HPoint& p : out.points)
    p = HPoint(numbers.round(p.x), numbers.round(p.y), numbers.round(p.z), numbers.round(p.w));
  if (!with_factors) out.factors.clear();
  for (double& f : out.factors) f = numbers.round(f);
  return out;
}

void ControlPointStack::configure(const RationalPatch& root, bool with_factors,
                                  const ArithFormat& format) {
  with_factors_ = with_factors;
  format_ = format;
  set_entry_bytes(cp_entry_bytes(root, with_factors, format));
}

ControlPointStack::ControlPointStack(sc_core::sc_module_name name, const StackParams& params,
                                     sc_core::sc_time clock_period)
    : SwapStack(name, params, clock_period, kRole), target("target") {
  target.bind(*this);
  if (params.spill == CpSpill::store) return;
  rebuilds_.emplace(stats_, "rebuilds", "count",
                    "dropped top entries rebuilt from the root patch (misses)");
  recomputed_subdivisions_.emplace(stats_, "recomputed_subdivisions", "count",
                                   "quadrant restores (two bisections each) of the rebuilds");
  recomputed_divisions_.emplace(stats_, "recomputed_divisions", "count",
                                "stage divisions of the rebuilds");
  recompute_cycles_.emplace(stats_, "recompute_cycles", "cycle",
                            "cycles the caller waited for rebuilds (in stall_cycles)");
}

void ControlPointStack::count_rebuild(std::int64_t subdivisions, std::int64_t divisions,
                                      std::int64_t cycles) {
  ++misses_;
  ++*rebuilds_;
  *recomputed_subdivisions_ += subdivisions;
  *recomputed_divisions_ += divisions;
  *recompute_cycles_ += cycles;
  stall_cycles_ += cycles;
}

}  // namespace rbsim::tlm
