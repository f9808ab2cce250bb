#include "scene/cad_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "scene/input_error.h"
#include "scene/iges_reader.h"

#ifdef RBSIM_WITH_OCCT
#include <setjmp.h>
#include <signal.h>

#include "scene/cad_occt.h"
#include <BRepAdaptor_Surface.hxx>
#include <BRepBuilderAPI_NurbsConvert.hxx>
#include <BRepTools.hxx>
#include <BRepTools_NurbsConvertModification.hxx>
#include <BRep_Tool.hxx>
#include <GCPnts_QuasiUniformDeflection.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <GeomConvert.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_BezierSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IFSelect_WorkLibrary.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESEntity.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_Check.hxx>
#include <Interface_EntityIterator.hxx>
#include <Interface_GeneralLib.hxx>
#include <Interface_GeneralModule.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <OSD.hxx>
#include <STEPControl_Reader.hxx>
#include <StepBasic_Product.hxx>
#include <StepData_StepModel.hxx>
#include <StepGeom_GeometricRepresentationItem.hxx>
#include <StepRepr_Representation.hxx>
#include <StepRepr_RepresentationItem.hxx>
#include <StepShape_Edge.hxx>
#include <StepShape_OrientedEdge.hxx>
#include <StepShape_TopologicalRepresentationItem.hxx>
#include <Standard_ErrorHandler.hxx>
#include <Standard_Failure.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <Transfer_TransientProcess.hxx>
#include <TransferBRep.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#endif

namespace rbsim {

#ifndef RBSIM_WITH_OCCT

bool occt_available() { return false; }

BrepModel load_brep(const std::string& path) {
  throw InputError(path, "rbsim was built without OpenCASCADE: STEP and IGES B-rep files "
                         "cannot be read (install libocct-*-dev and rebuild)");
}

#else

bool occt_available() { return true; }

namespace {

const char* surface_type_name(GeomAbs_SurfaceType t) {
  switch (t) {
    case GeomAbs_Plane: return "plane";
    case GeomAbs_Cylinder: return "cylinder";
    case GeomAbs_Cone: return "cone";
    case GeomAbs_Sphere: return "sphere";
    case GeomAbs_Torus: return "torus";
    case GeomAbs_BezierSurface: return "bezier";
    case GeomAbs_BSplineSurface: return "bspline";
    case GeomAbs_SurfaceOfRevolution: return "revolution";
    case GeomAbs_SurfaceOfExtrusion: return "extrusion";
    case GeomAbs_OffsetSurface: return "offset";
    case GeomAbs_OtherSurface: return "other";
  }
  return "other";
}

// OCCT writes its progress and messages to stdout: rbsim's output stays its own.
void silence_occt() {
  static const bool done = [] {
    const Handle(Message_Messenger)& m = Message::DefaultMessenger();
    m->RemovePrinters(STANDARD_TYPE(Message_Printer));
    return true;
  }();
  (void)done;
}

RationalPatch patch_of(const Geom_BSplineSurface& s) {
  const TColStd_Array1OfReal& ku = s.UKnotSequence();
  const TColStd_Array1OfReal& kv = s.VKnotSequence();
  std::vector<double> knots_u(ku.begin(), ku.end());
  std::vector<double> knots_v(kv.begin(), kv.end());
  const int nu = s.NbUPoles();
  const int nv = s.NbVPoles();
  std::vector<std::vector<glm::dvec4>> net(static_cast<std::size_t>(nu));
  for (int i = 1; i <= nu; ++i) {
    for (int j = 1; j <= nv; ++j) {
      const gp_Pnt p = s.Pole(i, j);
      net[static_cast<std::size_t>(i - 1)].emplace_back(p.X(), p.Y(), p.Z(), s.Weight(i, j));
    }
  }
  return make_patch(s.UDegree() + 1, s.VDegree() + 1, std::move(knots_u), std::move(knots_v),
                    net);
}

// The face's trim chains in the (u, v) of `s` (after SetNotPeriodic and a u reversal).
// Periodic surfaces: a curve lying a period away from the domain is shifted into it.
// `map` (when given) takes each shifted point from the face's own (u, v) to those of `s`
// and says whether it could (convert_face_directly); the trim is then empty and
// `mapped` false when one point could not.
Trim trim_of(const TopoDS_Face& face, const Geom_BSplineSurface& s, bool reversed,
             double u_period, double v_period, int& missing_curves,
             const std::function<bool(glm::dvec2&)>& map = nullptr, bool* mapped = nullptr,
             double sample_fraction = 1.0) {
  Trim trim;
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  BRepTools::UVBounds(face, u0, u1, v0, v1);
  const double diag = std::hypot(u1 - u0, v1 - v0);
  trim.tolerance = kTrimTolerance * diag;
  double su0 = 0, su1 = 0, sv0 = 0, sv1 = 0;
  s.Bounds(su0, su1, sv0, sv1);
  for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge edge = TopoDS::Edge(ex.Current());
    double first = 0, last = 0;
    const Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(edge, face, first, last);
    if (c.IsNull()) {
      ++missing_curves;
      continue;
    }
    Geom2dAdaptor_Curve curve(c, first, last);
    GCPnts_QuasiUniformDeflection sampler(curve, sample_fraction * trim.tolerance, first, last);
    std::vector<glm::dvec2> chain;
    if (sampler.IsDone() && sampler.NbPoints() >= 2) {
      for (int i = 1; i <= sampler.NbPoints(); ++i) {
        const gp_Pnt2d p = c->Value(sampler.Parameter(i));
        chain.emplace_back(p.X(), p.Y());
      }
    } else {
      const gp_Pnt2d a = c->Value(first), b = c->Value(last);
      chain = {{a.X(), a.Y()}, {b.X(), b.Y()}};
    }
    // Shift by whole periods so the chain's middle lies in the surface's domain.
    const glm::dvec2 mid = chain[chain.size() / 2];
    double du = 0.0, dv = 0.0;
    if (u_period > 0.0) {
      while (mid.x + du < su0 - trim.tolerance) du += u_period;
      while (mid.x + du > su1 + trim.tolerance) du -= u_period;
    }
    if (v_period > 0.0) {
      while (mid.y + dv < sv0 - trim.tolerance) dv += v_period;
      while (mid.y + dv > sv1 + trim.tolerance) dv -= v_period;
    }
    for (glm::dvec2& p : chain) {
      p += glm::dvec2(du, dv);
      if (map && !map(p)) {
        *mapped = false;
        return Trim{};
      }
      if (reversed) p.x = su0 + su1 - p.x;  // Geom_BSplineSurface::UReversedParameter
    }
    trim.chains.push_back(std::move(chain));
  }
  if (mapped != nullptr) *mapped = true;
  trim.finish();
  return trim;
}

// How BRepTools_NurbsConvertModification's B-spline of a surface parameterises one of the
// surface's own parameters: unchanged (lines, B-splines, a plane), or as a circle's angle,
// which GeomConvert turns into rational quadratic arcs (Convert_TgtThetaOver2) with knots at
// the arcs' end angles.
enum class ConvertedParameter { same, arc };

// The rational quadratic arcs of a parameter converted as an angle, from the B-spline's
// distinct knots: GeomConvert makes equal arcs over the face's range, so the knot spans are
// the arcs; but a face that spans a whole period is a segment of the full circle's periodic
// B-spline (its equal arcs start at the circle's origin), whose end spans are parts of arcs:
// then the arcs are the interior knots' spacing, laid from the first interior knot.
struct Arcs {
  std::vector<double> knots;
  double width = 0.0;  // > 0: arcs of this width from knots[1]; 0: the knot spans
};

Arcs arcs_of(const TColStd_Array1OfReal& distinct) {
  Arcs arcs;
  arcs.knots.assign(distinct.begin(), distinct.end());
  const std::vector<double>& k = arcs.knots;
  const std::size_t n = k.size() - 1;  // spans
  bool equal = true;
  for (std::size_t i = 1; i < n; ++i) {
    equal = equal && std::fabs((k[i + 1] - k[i]) - (k[1] - k[0])) <= 1e-12 * (k[n] - k[0]);
  }
  if (!equal && n >= 3) arcs.width = k[2] - k[1];
  return arcs;
}

// The B-spline parameter of angle `theta` on its arc [a, b]:
// u = a + (b - a)(1 + tan((theta - (a + b)/2)/2) / tan((b - a)/4)) / 2, the inverse of the
// rational quadratic arc's angle (exact at a, b and the arc's middle).
double arc_parameter(const Arcs& arcs, double theta) {
  double a = 0.0, b = 0.0;
  if (arcs.width > 0.0) {
    a = arcs.knots[1] + std::floor((theta - arcs.knots[1]) / arcs.width) * arcs.width;
    b = a + arcs.width;
  } else {
    const std::vector<double>& k = arcs.knots;
    std::size_t i = 0;
    while (i + 2 < k.size() && theta > k[i + 1]) ++i;
    a = k[i];
    b = k[i + 1];
  }
  return a + (b - a) * (1.0 + std::tan((theta - 0.5 * (a + b)) / 2.0) / std::tan((b - a) / 4.0)) /
                 2.0;
}

// The two parameters' conversions of `surface`'s type, or nothing for a type (an offset
// surface, a swept curve other than a line, circle or B-spline) left to NurbsConvert.
std::optional<std::pair<ConvertedParameter, ConvertedParameter>> converted_parameters(
    const Handle(Geom_Surface)& surface) {
  using P = ConvertedParameter;
  const GeomAdaptor_Surface adaptor(surface);
  const auto curve_parameter = [](GeomAbs_CurveType t) -> std::optional<P> {
    if (t == GeomAbs_Line || t == GeomAbs_BSplineCurve || t == GeomAbs_BezierCurve) return P::same;
    if (t == GeomAbs_Circle) return P::arc;
    return std::nullopt;
  };
  switch (adaptor.GetType()) {
    case GeomAbs_Plane:
    case GeomAbs_BSplineSurface:  // trimmed (Geom_RectangularTrimmedSurface): a segment
    case GeomAbs_BezierSurface: return std::make_pair(P::same, P::same);
    case GeomAbs_Cylinder:
    case GeomAbs_Cone: return std::make_pair(P::arc, P::same);
    case GeomAbs_Sphere:
    case GeomAbs_Torus: return std::make_pair(P::arc, P::arc);
    case GeomAbs_SurfaceOfRevolution: {
      const auto v = curve_parameter(adaptor.BasisCurve()->GetType());
      if (!v) return std::nullopt;
      return std::make_pair(P::arc, *v);
    }
    case GeomAbs_SurfaceOfExtrusion: {
      const auto u = curve_parameter(adaptor.BasisCurve()->GetType());
      if (!u) return std::nullopt;
      return std::make_pair(*u, P::same);
    }
    default: return std::nullopt;
  }
}

std::string product_name(const STEPControl_Reader& reader) {
  const Handle(StepData_StepModel) model = reader.StepModel();
  if (model.IsNull()) return {};
  for (int i = 1; i <= model->NbEntities(); ++i) {
    const Handle(StepBasic_Product) p = Handle(StepBasic_Product)::DownCast(model->Value(i));
    if (!p.IsNull() && !p->Name().IsNull() && p->Name()->Length() > 0) {
      return p->Name()->ToCString();
    }
  }
  return {};
}

// A STEP file ends with END-ISO-10303-21; (ISO 10303-21, 5.2): one without it was cut
// short, and OCCT would read the part before the cut. LINE: the last non-blank line.
void check_step_end(const std::string& text, const std::string& path) {
  static const std::string kEnd = "END-ISO-10303-21;";
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text.compare(first, 13, "ISO-10303-21;") != 0) {
    return;  // not a STEP file at all: OCCT's read refuses it
  }
  const std::size_t last = text.find_last_not_of(" \t\r\n");
  if (last + 1 >= kEnd.size() &&
      text.compare(last + 1 - kEnd.size(), kEnd.size(), kEnd) == 0) {
    return;
  }
  int line = 1;
  for (std::size_t k = 0; k < last; ++k) {
    // LF, CRLF and a lone CR each end one line.
    if (text[k] == '\n' || (text[k] == '\r' && text[k + 1] != '\n')) ++line;
  }
  throw InputError::at(path, line, "the file ends without END-ISO-10303-21;: cut short?");
}

// Where STEP instance #LABEL is defined (`#12 = ...`): the offset of its `#`, npos if the
// text has no such definition.
std::size_t step_instance_at(const std::string& text, int label) {
  const std::string tag = "#" + std::to_string(label);
  for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
    std::size_t e = at + tag.size();
    if (e < text.size() && std::isdigit(static_cast<unsigned char>(text[e]))) continue;  // #120
    while (e < text.size() && (text[e] == ' ' || text[e] == '\t')) ++e;
    if (e < text.size() && text[e] == '=') return at;
  }
  return std::string::npos;
}

// The line of STEP instance #LABEL, 0 if the text has none.
int step_instance_line(const std::string& text, int label) {
  const std::size_t at = step_instance_at(text, label);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// An ORIENTED_EDGE's start and end are its edge element's (ISO 10303-42): OCCT asks the
// element for them, and where the element is missing from the file or is an ORIENTED_EDGE
// itself (both are in OCCT's model as an ORIENTED_EDGE element), the questions never end
// and the stack overflows, which no signal handler survives
// (fuzz/step/corpus/crash-occt-undefined-edge-element*.stp). Such an edge is refused
// after OCCT's parse, before its transfer: OCCT's own model, so its lexer decides which
// instances exist (a stray quote in a hostile file reads differently to any other scan).
void check_step_oriented_edges(const Handle(Interface_InterfaceModel)& model, const std::string& text,
                               const std::string& path) {
  if (model.IsNull()) return;
  const Handle(StepData_StepModel) step = Handle(StepData_StepModel)::DownCast(model);
  for (int i = 1; i <= model->NbEntities(); ++i) {
    const Handle(StepShape_OrientedEdge) edge = Handle(StepShape_OrientedEdge)::DownCast(model->Value(i));
    if (edge.IsNull()) continue;
    const Handle(StepShape_Edge) element = edge->EdgeElement();
    if (!element.IsNull() && !element->IsKind(STANDARD_TYPE(StepShape_OrientedEdge))) continue;
    const int label = step.IsNull() ? i : step->IdentLabel(edge);
    throw InputError::at(path, step_instance_line(text, label),
                         fmt::format("ORIENTED_EDGE #{}: its edge element is missing or is an "
                                     "ORIENTED_EDGE (ISO 10303-42, rule WR1: an edge of an edge)",
                                     label));
  }
}

// The entity type of STEP instance #LABEL as the file spells it (`#12 = LINE(...)`: "LINE"),
// "a complex instance" for `#12 = ( ... )`, "an instance" where the text has no definition.
std::string step_instance_type(const std::string& text, int label) {
  const std::size_t at = step_instance_at(text, label);
  if (at == std::string::npos) return "an instance";
  std::size_t b = text.find('=', at) + 1;  // step_instance_at found it
  while (b < text.size() && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  if (b < text.size() && text[b] == '(') return "a complex instance";
  std::size_t e = b;
  while (e < text.size() && (std::isalnum(static_cast<unsigned char>(text[e])) || text[e] == '_')) ++e;
  return e > b ? text.substr(b, e - b) : std::string("an instance");
}

// OCCT's list of the entities `e` refers to (its protocol's FillShared); false where making
// it faulted (a hostile file's null field: a SURFACE_CURVE without its associated geometry).
// OCCT's signal handler (OcctSignals) jumps to the nearest error handler, which this is:
// OCC_CATCH_SIGNALS spelled out, as OCCT's own code is built with OCC_CONVERT_SIGNALS and
// rbsim's is not (without a handler OCCT aborts the process).
bool occt_references(const Interface_GeneralModule& module,
                     const Handle(Interface_InterfaceModel)& model, Standard_Integer cn,
                     const Handle(Standard_Transient)& e, Interface_EntityIterator& it) {
  try {
    Standard_ErrorHandler handler;
    if (setjmp(handler.Label())) {
      handler.Catches(STANDARD_TYPE(Standard_Failure));
      handler.Error()->Reraise();
    }
    module.FillShared(model, cn, e, it);
    return true;
  } catch (const Standard_Failure&) {
    return false;
  }
}

// Geometry and topology are defined constructively (ISO 10303-42): no curve, surface, edge
// or representation is defined through itself. A hostile file can make one so (a
// SURFACE_CURVE whose 3-D curve is itself: fuzz/step/corpus/crash-occt-curve-cycle*.stp);
// OCCT's transfer follows the definition without end (StepToGeom::MakeCurve calls itself)
// and the stack overflows, which no signal handler survives. So, after OCCT's parse and
// before its transfer, the references among representation items and representations
// (OCCT's own list of each entity's references, the protocol's FillShared) are searched for
// a cycle, depth first without recursion; the first one found is refused at its line.
void check_step_cycles(const Handle(Interface_InterfaceModel)& model,
                       const Handle(Interface_Protocol)& protocol, const std::string& text,
                       const std::string& path) {
  if (model.IsNull() || protocol.IsNull()) return;
  const Handle(StepData_StepModel) step = Handle(StepData_StepModel)::DownCast(model);
  const int n = model->NbEntities();
  const auto followed = [](const Handle(Standard_Transient)& e) {
    return !e.IsNull() && (e->IsKind(STANDARD_TYPE(StepRepr_RepresentationItem)) ||
                           e->IsKind(STANDARD_TYPE(StepRepr_Representation)));
  };
  Interface_GeneralLib lib(protocol);
  sigset_t mask;
  pthread_sigmask(SIG_SETMASK, nullptr, &mask);
  // The followed entities that `entity` refers to, by number in the model.
  const auto references = [&](int entity, std::vector<int>& out) {
    out.clear();
    const Handle(Standard_Transient) e = model->Value(entity);
    Handle(Interface_GeneralModule) module;
    Standard_Integer cn = 0;
    if (!lib.Select(e, module, cn) || module.IsNull()) return;
    Interface_EntityIterator it;
    if (!occt_references(*module, model, cn, e, it)) {
      // A field OCCT's own listing faults on: its transfer meets the same fault inside
      // its handlers (a root not transferred); the check follows nothing from here.
      pthread_sigmask(SIG_SETMASK, &mask, nullptr);  // the handler left the signal blocked
      return;
    }
    for (it.Start(); it.More(); it.Next()) {
      if (!followed(it.Value())) continue;
      const int k = model->Number(it.Value());
      if (k > 0) out.push_back(k);
    }
  };
  enum : unsigned char { kNew, kOnPath, kDone };
  std::vector<unsigned char> state(static_cast<std::size_t>(n) + 1, kNew);
  struct Frame {
    int entity;
    std::vector<int> next;
    std::size_t at = 0;
  };
  std::vector<Frame> path_stack;
  for (int root = 1; root <= n; ++root) {
    if (state[static_cast<std::size_t>(root)] != kNew || !followed(model->Value(root))) continue;
    path_stack.push_back(Frame{root, {}, 0});
    references(root, path_stack.back().next);
    state[static_cast<std::size_t>(root)] = kOnPath;
    while (!path_stack.empty()) {
      Frame& f = path_stack.back();
      if (f.at == f.next.size()) {
        state[static_cast<std::size_t>(f.entity)] = kDone;
        path_stack.pop_back();
        continue;
      }
      const int k = f.next[f.at++];
      const unsigned char st = state[static_cast<std::size_t>(k)];
      if (st == kDone) continue;
      if (st == kOnPath) {  // a cycle: k ... f.entity -> k
        const auto label = [&](int e) { return step.IsNull() ? e : step->IdentLabel(model->Value(e)); };
        std::string cycle;
        bool in = false;
        for (const Frame& g : path_stack) {
          in = in || g.entity == k;
          if (in) cycle += fmt::format("#{} -> ", label(g.entity));
        }
        cycle += fmt::format("#{}", label(k));
        throw InputError::at(
            path, step_instance_line(text, label(k)),
            fmt::format("{} #{} is defined through itself ({}): geometry and topology cannot refer "
                        "to themselves (ISO 10303-42)",
                        step_instance_type(text, label(k)), label(k), cycle));
      }
      state[static_cast<std::size_t>(k)] = kOnPath;
      Frame g{k, {}, 0};
      references(k, g.next);
      path_stack.push_back(std::move(g));  // f is not used past here (the vector may move)
    }
  }
}

// Entities OpenCASCADE read with a fail or made no shape of: roots whose transfer gave no
// face (STEP) or no shape (IGES, whose roots include curves and annotations), and geometric
// or topological entities with a fail in the read or transfer checks (a face whose surface
// is missing: the shape lacks it). Fails on styles, names and the like are not counted.
// Returns how many; `types` lists them "TYPE ×n, ..." (STEP names, IGES entity numbers).
int lost_entities(XSControl_Reader& reader, bool step, std::string& types) {
  const Handle(XSControl_WorkSession) ws = reader.WS();
  const Handle(Transfer_TransientProcess) tp = ws->TransferReader()->TransientProcess();
  const Handle(Interface_InterfaceModel) model = ws->Model();
  auto type_of = [&](const Handle(Standard_Transient)& e) -> std::string {
    if (step) return model.IsNull() ? "unknown" : model->TypeName(e, Standard_False);
    const Handle(IGESData_IGESEntity) iges = Handle(IGESData_IGESEntity)::DownCast(e);
    return iges.IsNull() ? "unknown" : fmt::format("entity {}", iges->TypeNumber());
  };
  auto geometric = [&](const Handle(Standard_Transient)& e) {
    if (step) {
      return e->IsKind(STANDARD_TYPE(StepGeom_GeometricRepresentationItem)) ||
             e->IsKind(STANDARD_TYPE(StepShape_TopologicalRepresentationItem));
    }
    const Handle(IGESData_IGESEntity) iges = Handle(IGESData_IGESEntity)::DownCast(e);
    const int n = iges.IsNull() ? 0 : iges->TypeNumber();
    return (n >= 100 && n < 200) || (n >= 500 && n < 600);  // geometry, B-rep topology
  };
  std::set<const Standard_Transient*> seen;
  std::map<std::string, int> by_type;
  auto add = [&](const Handle(Standard_Transient)& e) {
    if (seen.insert(e.get()).second) ++by_type[type_of(e)];
  };
  auto add_fails = [&](Interface_CheckIterator checks) {
    for (checks.Start(); checks.More(); checks.Next()) {
      const Handle(Interface_Check)& c = checks.Value();
      if (c->HasFailed() && !c->Entity().IsNull() && geometric(c->Entity())) add(c->Entity());
    }
  };
  add_fails(ws->ModelCheckList());
  if (!tp.IsNull()) add_fails(tp->CheckList(Standard_False));
  for (int i = 1; i <= reader.NbRootsForTransfer(); ++i) {
    const Handle(Standard_Transient) root = reader.RootForTransfer(i);
    const TopoDS_Shape shape = tp.IsNull() ? TopoDS_Shape() : TransferBRep::ShapeResult(tp, root);
    if (shape.IsNull() || (step && !TopExp_Explorer(shape, TopAbs_FACE).More())) add(root);
  }
  types.clear();
  for (const auto& [type, n] : by_type) {
    types += fmt::format("{}{} \u00d7{}", types.empty() ? "" : ", ", type, n);
  }
  return static_cast<int>(seen.size());
}

}  // namespace

TopoDS_Shape read_brep_shape(const std::string& path, std::string& name, int& untransferred,
                             std::string* untransferred_types, bool* named_by_stem) {
  silence_occt();
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool step = ext == ".stp" || ext == ".step";
  if (!step && ext != ".igs" && ext != ".iges") {
    throw InputError(path, "expected a .stp, .step, .igs or .iges file");
  }
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "cannot read: no such file");
  }
  // Damage OCCT would read past (a cut, a stray line) is refused before it reads the file.
  const std::string text = read_text_file(path);
  if (step) {
    check_step_end(text, path);
  } else {
    check_iges_structure(text, path);
  }
  TopoDS_Shape shape;
  std::string types;
  try {
    const OcctSignals signals;
    if (step) {
      STEPControl_Reader reader;
      // XSControl_Reader::ReadFile in its three steps, the check between the parse and the
      // model's own checks (SetModel), which already follow oriented edges.
      const Handle(XSControl_WorkSession) ws = reader.WS();
      Handle(Interface_InterfaceModel) model;
      if (ws->WorkLibrary().IsNull() || ws->Protocol().IsNull() ||
          ws->WorkLibrary()->ReadFile(path.c_str(), model, ws->Protocol()) != 0 || model.IsNull()) {
        throw InputError(path, "not a readable STEP file (OpenCASCADE could not parse it)");
      }
      check_step_oriented_edges(model, text, path);
      check_step_cycles(model, ws->Protocol(), text, path);
      ws->SetModel(model);
      ws->SetLoadedFile(path.c_str());
      ws->InitTransferReader(4);
      reader.TransferRoots();
      untransferred = lost_entities(reader, true, types);
      if (reader.NbShapes() > 0) shape = reader.OneShape();
      name = product_name(reader);
    } else {
      IGESControl_Reader reader;
      if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) {
        throw InputError(path, "not a readable IGES file (OpenCASCADE could not parse it)");
      }
      reader.TransferRoots();
      untransferred = lost_entities(reader, false, types);
      if (reader.NbShapes() > 0) shape = reader.OneShape();
      const Handle(IGESData_IGESModel) m = reader.IGESModel();
      if (!m.IsNull() && !m->GlobalSection().FileName().IsNull()) {
        name = m->GlobalSection().FileName()->ToCString();
      }
    }
  } catch (const InputError&) {
    throw;
  } catch (const Standard_Failure& e) {
    throw InputError(path, fmt::format("OpenCASCADE failed to read it: {}", e.GetMessageString()));
  }
  if (named_by_stem != nullptr) *named_by_stem = name.empty();
  if (name.empty()) name = std::filesystem::path(path).stem().string();
  if (untransferred_types != nullptr) *untransferred_types = types;
  if (shape.IsNull()) {
    throw InputError(path, untransferred > 0
                               ? fmt::format("no shape could be read from the file: {} entities "
                                             "not transferred ({})",
                                             untransferred, types)
                               : "no shape could be read from the file");
  }
  return shape;
}

// The B-spline of `s` as a patch, the trims given: a reversed face's u is reversed.
void finish_face(ConvertedFace& c, Geom_BSplineSurface& s) {
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  s.Bounds(u0, u1, v0, v1);
  c.u_sum = u0 + u1;
  if (c.reversed) s.UReverse();
  c.patch = patch_of(s);
}

// The period of a surface's parameter that is periodic, else 0; then made non-periodic.
std::pair<double, double> unperiodic(Geom_BSplineSurface& s) {
  const double u_period = s.IsUPeriodic() ? s.UPeriod() : 0.0;
  const double v_period = s.IsVPeriodic() ? s.VPeriod() : 0.0;
  if (s.IsUPeriodic()) s.SetUNotPeriodic();
  if (s.IsVPeriodic()) s.SetVNotPeriodic();
  return {u_period, v_period};
}

// The face converted without BRepBuilderAPI_NurbsConvert: its surface by the same
// BRepTools_NurbsConvertModification::NewSurface that NurbsConvert calls (so the same
// B-spline, bit for bit), and its trims sampled on the face's own curves and mapped to the
// B-spline's (u, v) by the conversion's known parameterisation (converted_parameters)
// instead of NurbsConvert's re-projection of every edge onto the new surface, which is
// most of a cold read (docs/cad.md). Every mapped point is checked on both surfaces; the
// face is left to NurbsConvert (nothing returned) when one lies farther apart than the
// face's tolerance, or its type's parameterisation is not known.
std::optional<ConvertedFace> convert_face_directly(const TopoDS_Face& face) {
  TopLoc_Location location;
  const Handle(Geom_Surface) original = BRep_Tool::Surface(face, location);
  if (original.IsNull()) return std::nullopt;
  Handle(Geom_BSplineSurface) s = Handle(Geom_BSplineSurface)::DownCast(original);
  std::pair<ConvertedParameter, ConvertedParameter> parameters{ConvertedParameter::same,
                                                               ConvertedParameter::same};
  bool converted = false;
  if (!s.IsNull()) {
    s = Handle(Geom_BSplineSurface)::DownCast(s->Copy());
  } else if (!Handle(Geom_BezierSurface)::DownCast(original).IsNull()) {
    s = GeomConvert::SurfaceToBSplineSurface(original);  // its (u, v) in [0, 1] unchanged
  } else {
    const auto p = converted_parameters(original);
    if (!p) return std::nullopt;
    parameters = *p;
    converted = true;
    Handle(BRepTools_NurbsConvertModification) modification =
        new BRepTools_NurbsConvertModification();
    Handle(Geom_Surface) new_surface;
    TopLoc_Location converted_location;
    Standard_Real tolerance = 0.0;
    Standard_Boolean reverse_wires = Standard_False, reverse_face = Standard_False;
    if (!modification->NewSurface(face, new_surface, converted_location, tolerance, reverse_wires,
                                  reverse_face) ||
        reverse_wires || reverse_face) {
      return std::nullopt;
    }
    s = Handle(Geom_BSplineSurface)::DownCast(new_surface);
    if (s.IsNull()) return std::nullopt;
    s = Handle(Geom_BSplineSurface)::DownCast(s->Copy());
  }
  // The original's periods: the face's curves are shifted into the domain by them.
  const double u_period = original->IsUPeriodic() ? original->UPeriod() : 0.0;
  const double v_period = original->IsVPeriodic() ? original->VPeriod() : 0.0;
  unperiodic(*s);

  ConvertedFace c;
  c.reversed = face.Orientation() == TopAbs_REVERSED;
  // Unconverted B-splines and Bezier patches keep the face's (u, v); anything converted is
  // checked point by point.
  const bool same = !converted;
  const double tolerance = BRep_Tool::Tolerance(face);
  TColStd_Array1OfReal u_knots(1, s->NbUKnots()), v_knots(1, s->NbVKnots());
  s->UKnots(u_knots);
  s->VKnots(v_knots);
  const Arcs u_arcs = arcs_of(u_knots), v_arcs = arcs_of(v_knots);
  const auto map = [&](glm::dvec2& p) {
    const gp_Pnt on_face = original->Value(p.x, p.y);
    if (parameters.first == ConvertedParameter::arc) p.x = arc_parameter(u_arcs, p.x);
    if (parameters.second == ConvertedParameter::arc) p.y = arc_parameter(v_arcs, p.y);
    return std::isfinite(p.x) && std::isfinite(p.y) &&
           on_face.Distance(s->Value(p.x, p.y)) <= tolerance;
  };
  bool mapped = true;
  // A mapped chord bends by at most 1/cos^2 of a quarter arc (1.33 at 120 degrees), so a
  // face with arcs is sampled at half the tolerance.
  const bool any_arc = parameters.first == ConvertedParameter::arc ||
                       parameters.second == ConvertedParameter::arc;
  c.trim = trim_of(face, *s, c.reversed, u_period, v_period, c.missing_curves,
                   same ? std::function<bool(glm::dvec2&)>() : map, &mapped, any_arc ? 0.5 : 1.0);
  if (!mapped) return std::nullopt;
  if (!location.IsIdentity()) s->Transform(location.Transformation());
  finish_face(c, *s);
  return c;
}

ConvertedFace convert_face_by_nurbs_convert(const TopoDS_Face& face) {
  ConvertedFace c;
  BRepBuilderAPI_NurbsConvert convert(face, /*Copy=*/Standard_True);
  const TopoDS_Face nurbs = TopoDS::Face(convert.Shape());
  const Handle(Geom_Surface) surface = BRep_Tool::Surface(nurbs);  // location applied
  Handle(Geom_BSplineSurface) s = Handle(Geom_BSplineSurface)::DownCast(surface);
  if (s.IsNull()) s = GeomConvert::SurfaceToBSplineSurface(surface);
  s = Handle(Geom_BSplineSurface)::DownCast(s->Copy());
  const auto [u_period, v_period] = unperiodic(*s);
  c.reversed = face.Orientation() == TopAbs_REVERSED;
  c.trim = trim_of(nurbs, *s, c.reversed, u_period, v_period, c.missing_curves);
  finish_face(c, *s);
  return c;
}

ConvertedFace convert_face(const TopoDS_Face& face) {
  if (std::optional<ConvertedFace> c = convert_face_directly(face)) return std::move(*c);
  return convert_face_by_nurbs_convert(face);
}

BrepModel load_brep(const std::string& path) {
  BrepModel model;
  int untransferred = 0;
  std::string types;
  const TopoDS_Shape shape =
      read_brep_shape(path, model.name, untransferred, &types, &model.named_by_stem);

  int missing_curves = 0, not_converted = 0;
  const OcctSignals signals;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face face = TopoDS::Face(ex.Current());
    ++model.faces;
    try {
      ++model.surface_types[surface_type_name(BRepAdaptor_Surface(face, false).GetType())];
      ConvertedFace c = convert_face(face);
      missing_curves += c.missing_curves;
      model.patches.push_back(std::move(c.patch));
      model.trims.push_back(std::move(c.trim));
    } catch (const Standard_Failure&) {
      ++not_converted;
    } catch (const GeometryError&) {
      ++not_converted;
    }
  }
  model.unsupported = untransferred + not_converted;
  const std::string lost =
      untransferred > 0 ? fmt::format("{} entities not transferred ({})", untransferred, types)
                        : "";
  if (model.patches.empty()) {
    const std::string problem = model.faces == 0 ? "the file holds no faces"
                                                 : "no face could be converted to a B-spline";
    throw InputError(path, lost.empty() ? problem : problem + ": " + lost);
  }
  if (!lost.empty()) model.warnings.push_back(fmt::format("{}: {}", path, lost));
  if (not_converted > 0) {
    model.warnings.push_back(fmt::format("{}: {} faces not converted to a B-spline (skipped)",
                                         path, not_converted));
  }
  if (missing_curves > 0) {
    model.warnings.push_back(fmt::format("{}: {} trim edges without a curve on their face "
                                         "(ignored)",
                                         path, missing_curves));
  }
  return model;
}

// OcctSignals (cad_occt.h).
OcctSignals::OcctSignals() {
  pthread_sigmask(SIG_SETMASK, nullptr, &mask_);
  for (int s = 1; s < NSIG; ++s) sigaction(s, nullptr, &saved_[s]);
  OSD::SetSignal(Standard_False);  // false: floating-point exceptions stay off
  // OCCT's handlers for the faults only: an interrupt or a termination request during a read
  // is the user's (Ctrl-C, a sweep's point timeout), not a failure of the file (OCCT's
  // handler made SIGINT an OSD_SIGINT: a file reported as bad, or an abort).
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaction(s, &saved_[s], nullptr);
}

OcctSignals::~OcctSignals() {
  for (int s = 1; s < NSIG; ++s) sigaction(s, &saved_[s], nullptr);  // KILL, STOP: EINVAL
  pthread_sigmask(SIG_SETMASK, &mask_, nullptr);
}

#endif

}  // namespace rbsim
