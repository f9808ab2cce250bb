// Operation DAG of the modified Oslo algorithm (Fig. 6) and the classic one (Fig. 5) on a
// register field of k slots. Register semantics give the edges: a read depends on the
// register's current writer (true dependency), a write must not issue before the readers
// of the value it overwrites (anti dependency) and must complete after the previous
// writer (output dependency), so consecutive points reuse the field without renaming.
#include <algorithm>
#include <stdexcept>

#include "datapath/schedule.h"

namespace rbsim::datapath {
namespace {

class DagBuilder {
 public:
  DagBuilder(const DatapathParams& p, int order, long points)
      : p_(p), k_(order), groups_((p.coords + p.lanes - 1) / p.lanes) {
    dag_.order = order;
    dag_.points = points;
    dag_.lane_groups = groups_;
    const std::size_t regs = static_cast<std::size_t>(p.register_fields * k_ * (1 + groups_));
    writer_.assign(regs, -1);
    readers_.assign(regs, {});
  }

  OpDag build() {
    int prev_cmp = -1;
    for (long j = 0; j < dag_.points; ++j) {
      point_ = j;
      field_ = static_cast<int>(j % p_.register_fields);  // consecutive points alternate
      cmp_ = -1;
      if (!p_.precomputed_knots) {
        // t_j ascend, so mu is found by advancing from the previous point's interval.
        begin_unit_op(0);
        cmp_ = emit(OpKind::cmp, "mu", Phase::r, 1, {prev_cmp}, {});
        prev_cmp = cmp_;
      }
      for (int s = 0; s < k_; ++s) computation(0, s);  // for i := mu-k+1 to mu
      for (int r = 1; r < k_; ++r)
        for (int s = k_ - 1; s >= r; --s) computation(r, s);  // for i := mu downto ...
      if (!p_.postponed_division && p_.unit != UnitKind::classic) {
        begin_unit_op(k_ - 1);
        for (int g = 0; g < groups_; ++g)
          emit(OpKind::div, "d" + lane(g), Phase::r, coords(g), {}, {r_reg(k_ - 1, g), f_reg(k_ - 1)});
      }
    }
    return std::move(dag_);
  }

 private:
  int f_reg(int slot) const { return (field_ * k_ + slot) * (1 + groups_); }
  int r_reg(int slot, int g) const { return f_reg(slot) + 1 + g; }
  int coords(int g) const { return std::min(p_.lanes, p_.coords - g * p_.lanes); }
  std::string lane(int g) const { return groups_ == 1 ? "" : ".g" + std::to_string(g); }

  void begin_unit_op(int slot) {
    round_ = 0;
    slot_ = slot;
    update_ = -1;
  }

  // One (R_i, f_i) computation of round r on slot s: an update, or (r == 0) a load.
  void computation(int r, int s) {
    round_ = r;
    slot_ = s;
    Update u;
    u.point = point_;
    u.round = r;
    u.slot = s;
    u.load = r == 0;
    u.cu = s % p_.cus;
    update_ = static_cast<int>(dag_.updates.size());
    dag_.updates.push_back(u);
    if (r == 0 && p_.load_path == LoadPath::direct) {
      const int id = emit(OpKind::load, "P", Phase::r, p_.coords, {cmp_}, {});
      for (int g = 0; g < groups_; ++g) write(r_reg(s, g), id);
      if (p_.unit != UnitKind::classic) write(f_reg(s), id);
    } else if (p_.unit == UnitKind::classic) {
      classic(r, s);
    } else {
      modified(r, s);
    }
    commit_writes();
  }

  // Fig. 6 inner loop body. A load (r == 0) is the same sequence with identity
  // coefficients and inputs (P_i, 0, 1, carried f) that come from outside the field.
  void modified(int r, int s) {
    const bool load = r == 0;
    int a = cmp_, b = cmp_, c = cmp_;
    if (!load && !p_.precomputed_knots) {
      a = emit(OpKind::sub, "a", Phase::r, 1, {cmp_}, {});  // t_{j+k-r} - tau_i
      b = emit(OpKind::sub, "b", Phase::r, 1, {cmp_}, {});  // tau_{i+k-r} - t_{j+k-r}
    }
    const std::vector<int> f_prev = load ? std::vector<int>{} : std::vector<int>{f_reg(s - 1)};
    const std::vector<int> f_self = load ? std::vector<int>{} : std::vector<int>{f_reg(s)};
    const int t1 = emit(OpKind::mul, "T1", Phase::r, 1, {a}, f_prev);
    const int t2 = emit(OpKind::mul, "T2", Phase::r, 1, {b}, f_self);
    for (int g = 0; g < groups_; ++g) {
      const std::vector<int> r_self = load ? std::vector<int>{} : std::vector<int>{r_reg(s, g)};
      const std::vector<int> r_prev =
          load ? std::vector<int>{} : std::vector<int>{r_reg(s - 1, g)};
      const int u1 = emit(OpKind::mul, "U1" + lane(g), Phase::r, coords(g), {t1, cmp_}, r_self);
      const int u2 = emit(OpKind::mul, "U2" + lane(g), Phase::r, coords(g), {t2}, r_prev);
      write(r_reg(s, g), emit(OpKind::add, "R" + lane(g), Phase::r, coords(g), {u1, u2}, {}));
    }
    if (!load && !p_.precomputed_knots)
      c = emit(OpKind::sub, "c", Phase::f, 1, {cmp_}, {});  // tau_{i+k-r} - tau_i
    const int g1 = emit(OpKind::mul, "G", Phase::f, 1, {c}, f_prev);
    write(f_reg(s), emit(OpKind::mul, "f", Phase::f, 1, {g1}, f_self));
  }

  // Fig. 5: P^{r+1}_i = (a P^r_i + b P^r_{i-1}) / c, no normalizer f.
  void classic(int r, int s) {
    const bool load = r == 0;
    int a = cmp_, b = cmp_, c = cmp_;
    if (!load && !p_.precomputed_knots) {
      a = emit(OpKind::sub, "a", Phase::r, 1, {cmp_}, {});
      b = emit(OpKind::sub, "b", Phase::r, 1, {cmp_}, {});
      c = emit(OpKind::sub, "c", Phase::r, 1, {cmp_}, {});
    }
    for (int g = 0; g < groups_; ++g) {
      const std::vector<int> r_self = load ? std::vector<int>{} : std::vector<int>{r_reg(s, g)};
      const std::vector<int> r_prev =
          load ? std::vector<int>{} : std::vector<int>{r_reg(s - 1, g)};
      const int x = emit(OpKind::mul, "aR" + lane(g), Phase::r, coords(g), {a}, r_self);
      const int y = emit(OpKind::mul, "bR" + lane(g), Phase::r, coords(g), {b}, r_prev);
      const int sum = emit(OpKind::add, "sum" + lane(g), Phase::r, coords(g), {x, y}, {});
      write(r_reg(s, g), emit(OpKind::div, "R" + lane(g), Phase::r, coords(g), {sum, c}, {}));
    }
  }

  int emit(OpKind kind, std::string label, Phase phase, int n_coords,
           std::initializer_list<int> deps, const std::vector<int>& reads) {
    Op op;
    op.kind = kind;
    op.label = std::move(label);
    op.point = point_;
    op.round = round_;
    op.slot = slot_;
    op.update = update_;
    op.phase = phase;
    op.coords = n_coords;
    for (int d : deps)
      if (d >= 0) op.preds.push_back(d);
    const int id = static_cast<int>(dag_.ops.size());
    for (int reg : reads) {
      const auto r = static_cast<std::size_t>(reg);
      if (writer_[r] >= 0) op.preds.push_back(writer_[r]);
      readers_[r].push_back(id);
    }
    dedupe(op.preds);
    dag_.ops.push_back(std::move(op));
    if (update_ >= 0) dag_.updates[static_cast<std::size_t>(update_)].ops.push_back(id);
    return id;
  }

  // Writes take effect at the end of the computation: all its reads see the old values.
  void write(int reg, int op) { pending_.emplace_back(reg, op); }

  void commit_writes() {
    for (const auto& [reg, id] : pending_) {
      const auto r = static_cast<std::size_t>(reg);
      Op& op = dag_.ops[static_cast<std::size_t>(id)];
      for (int reader : readers_[r])
        if (reader != id) op.anti.push_back(reader);
      if (writer_[r] >= 0 && writer_[r] != id) op.preds.push_back(writer_[r]);
      dedupe(op.preds);
      dedupe(op.anti);
      writer_[r] = id;
      readers_[r].clear();
    }
    pending_.clear();
  }

  static void dedupe(std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  const DatapathParams& p_;
  int k_;
  int groups_;
  OpDag dag_;
  std::vector<int> writer_;
  std::vector<std::vector<int>> readers_;
  std::vector<std::pair<int, int>> pending_;
  long point_ = 0;
  int round_ = 0;
  int slot_ = -1;
  int update_ = -1;
  int cmp_ = -1;
  int field_ = 0;
};

}  // namespace

OpDag build_dag(const DatapathParams& p, int order, long points) {
  const DatapathParams r = resolve(p, order);
  if (points < 1) throw std::invalid_argument("points must be >= 1, got " + std::to_string(points));
  return DagBuilder(r, order, points).build();
}

}  // namespace rbsim::datapath
