#include "scene/yaml_input.h"

#include <yaml-cpp/eventhandler.h>

#include <cstdint>
#include <algorithm>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "scene/input_error.h"
#include "scene/resource_limits.h"

namespace rbsim {

int yaml_line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

const char* yaml_kind(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Undefined: return "nothing";
  }
  return "?";
}

std::string name_list(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void check_map(const YAML::Node& map, const std::string& source, const std::string& what,
               const std::vector<std::string>& known, bool null_is_empty) {
  const auto fail = [&](const YAML::Node& at, const std::string& problem) {
    throw InputError::at(source, yaml_line(at), what + ": " + problem);
  };
  if (null_is_empty && map.IsNull()) return;
  if (!map.IsMap()) fail(map, std::string("expected a map, got ") + yaml_kind(map));
  std::set<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail(kv.first, "keys must be names");
    const std::string& key = kv.first.Scalar();
    if (!seen.insert(key).second) fail(kv.first, "duplicate key '" + key + "'");
    if (!known.empty() && std::find(known.begin(), known.end(), key) == known.end()) {
      fail(kv.first, "unknown key '" + key + "' (expected " + name_list(known) + ")");
    }
  }
}

namespace {

// Notes the first node of a document (its mark), ignoring everything else: a document
// with no node is an empty one, which YAML::Load also treats as the end.
class FirstNode : public YAML::EventHandler {
 public:
  bool seen = false;
  YAML::Mark mark;
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { note(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    note(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnMapEnd() override {}

 private:
  void note(const YAML::Mark& m) {
    if (!seen) mark = m;
    seen = true;
  }
};

// Counts a document's nodes as every reader will visit them, an alias as often as it is
// used and as many nodes as its anchor's node holds, from the parser's events: one pass
// over the text however far the aliases expand (a walk over the loaded nodes cost up to
// the limit: 5 million node visits to refuse a 256-byte alias bomb). Counts saturate; an
// alias inside the node its anchor names (yaml-cpp loads it as a cycle) never ends.
class ExpansionCount : public YAML::EventHandler {
 public:
  explicit ExpansionCount(std::uint64_t max_nodes) : max_(max_nodes) {}
  bool exceeded = false, endless = false;
  std::uint64_t count = 0;  // nodes so far when the limit was exceeded (else the total)
  YAML::Mark mark;          // the node that took the count above the limit

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override { leaf(m, anchor); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    const std::uint64_t n = anchor < sizes_.size() ? sizes_[anchor] : 1;
    if (n == kOpen && !exceeded) endless = true;
    add(m, n);
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(m, anchor);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(m, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(m, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  static constexpr std::uint64_t kOpen = std::numeric_limits<std::uint64_t>::max();
  static std::uint64_t sum(std::uint64_t a, std::uint64_t b) { return a > kOpen - b ? kOpen : a + b; }
  // n nodes at m; those of a leaf or an alias belong to the open container (a container's
  // own size goes to its parent when it closes).
  void add(const YAML::Mark& m, std::uint64_t n, bool in_open_container = true) {
    total_ = sum(total_, n);
    if (in_open_container && !open_.empty()) open_.back().size = sum(open_.back().size, n);
    if (!exceeded) count = total_;
    if (total_ > max_ && !exceeded) {
      exceeded = true;
      mark = m;
    }
  }
  void size_anchor(YAML::anchor_t anchor, std::uint64_t n) {
    if (anchor == YAML::NullAnchor) return;
    if (anchor >= sizes_.size()) sizes_.resize(anchor + 1, 1);
    sizes_[anchor] = n;
  }
  void leaf(const YAML::Mark& m, YAML::anchor_t anchor) {
    add(m, 1);
    size_anchor(anchor, 1);
  }
  void open(const YAML::Mark& m, YAML::anchor_t anchor) {
    add(m, 1, false);
    size_anchor(anchor, kOpen);  // an alias to it from inside is endless
    open_.push_back({anchor, 1});
  }
  void close() {
    const Open done = open_.back();
    open_.pop_back();
    size_anchor(done.anchor, done.size);
    // Its nodes are in total_ already; now the enclosing container holds them too.
    if (!open_.empty()) open_.back().size = sum(open_.back().size, done.size);
  }

  struct Open {
    YAML::anchor_t anchor;
    std::uint64_t size;  // nodes so far, itself included
  };
  std::uint64_t max_;
  std::uint64_t total_ = 0;
  std::vector<Open> open_;
  std::vector<std::uint64_t> sizes_;  // by anchor id (the parser numbers them 1, 2, ...)
};

}  // namespace

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
    // A second document: the parser is asked for exactly two (yaml-cpp 0.7's LoadAll can
    // loop forever on malformed input; the fuzzer found ",# 1~]\ns").
    std::istringstream in(text);
    YAML::Parser parser(in);
    ExpansionCount first(limit(LimitId::yaml_nodes));
    FirstNode second;
    if (parser.HandleNextDocument(first)) {
      if (first.endless) {
        throw InputError::at(source, first.mark.line + 1,
                             "an alias inside the node its anchor names: the document never ends "
                             "when its aliases are expanded");
      }
      if (first.exceeded) {
        throw InputError::at(source, first.mark.line + 1,
                             limit_problem(LimitId::yaml_nodes,
                                           "the document with its aliases expanded (nodes so far)",
                                           first.count));
      }
      if (parser.HandleNextDocument(second) && second.seen) {
        throw InputError::at(source, second.mark.line + 1,
                             "a second YAML document: a file holds one (remove the '---' line)");
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError::at(source, e.mark.line + 1, "YAML syntax: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) return YAML::Node();
  return root;
}

}  // namespace rbsim
