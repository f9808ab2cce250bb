#include "scene/yaml_input.h"

#include <yaml-cpp/eventhandler.h>

#include <sstream>
#include <vector>

#include "scene/input_error.h"
#include "scene/resource_limits.h"

namespace rbsim {

int yaml_line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

namespace {

// Counts nodes as every reader will visit them (an alias once per use), stopping at the
// limit: the walk itself costs at most the limit.
void check_expansion(const YAML::Node& root, const std::string& source) {
  const std::uint64_t max_nodes = limit(LimitId::yaml_nodes);
  std::uint64_t count = 0;
  std::vector<YAML::Node> todo{root};
  while (!todo.empty()) {
    const YAML::Node node = todo.back();
    todo.pop_back();
    if (++count > max_nodes) {
      throw InputError::at(source, yaml_line(node),
                           limit_problem(LimitId::yaml_nodes,
                                         "the document with its aliases expanded (nodes so far)",
                                         count));
    }
    if (node.IsSequence()) {
      for (const auto& item : node) todo.push_back(item);
    } else if (node.IsMap()) {
      for (const auto& kv : node) {
        todo.push_back(kv.first);
        todo.push_back(kv.second);
      }
    }
  }
}

}  // namespace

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

}  // namespace

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
    // A second document: the parser is asked for exactly two (yaml-cpp 0.7's LoadAll can
    // loop forever on malformed input; the fuzzer found ",# 1~]\ns").
    std::istringstream in(text);
    YAML::Parser parser(in);
    FirstNode first, second;
    if (parser.HandleNextDocument(first) && parser.HandleNextDocument(second) && second.seen) {
      throw InputError::at(source, second.mark.line + 1,
                           "a second YAML document: a file holds one (remove the '---' line)");
    }
  } catch (const YAML::Exception& e) {
    throw InputError::at(source, e.mark.line + 1, "YAML syntax: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) return YAML::Node();
  check_expansion(root, source);
  return root;
}

}  // namespace rbsim
