// The OpenCASCADE side of cad_reader.h, for code that holds OCCT shapes itself (the tests
// compare against OCCT's own classifier and ray intersector). Only with RBSIM_WITH_OCCT.
#pragma once

#include <signal.h>

#include <optional>
#include <string>

#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include "golden/patch.h"
#include "scene/trim.h"

namespace rbsim {

// OpenCASCADE's signal handlers for the scope of a read or conversion: a fault inside OCCT
// (a hostile STEP file makes its transfer dereference a null point) becomes a
// Standard_Failure, which OCCT's transfer counts as a root not transferred and rbsim turns
// into a warning or an InputError, instead of killing rbsim. OSD::SetSignal replaces the
// handlers of most signals; rbsim's own are put back at once for SIGINT, SIGTERM, SIGHUP and
// SIGQUIT (an interrupt is not a fault of the file), and for every signal on leaving. OCCT
// throws out of its handler, so the signal stays blocked (no sigreturn): the mask is put
// back too, else the next fault would kill the process outright.
class OcctSignals {
 public:
  OcctSignals();
  ~OcctSignals();
  OcctSignals(const OcctSignals&) = delete;
  OcctSignals& operator=(const OcctSignals&) = delete;

 private:
  sigset_t mask_{};
  struct sigaction saved_[NSIG] = {};
};

// The shape of a STEP or IGES file (TransferRoots + OneShape), OCCT's messages silenced.
// `name`: the product or file name (empty when the file has none); `untransferred`: roots
// OCCT could not transfer, and `untransferred_types` (when given) them by type, "TYPE ×n,
// ...". An IGES file's structure is checked first (check_iges_structure), a STEP file must
// end with END-ISO-10303-21;. Throws InputError "FILE: problem" or "FILE:LINE: problem".
// `named_by_stem` (when given): the file has no name and `name` is the path's stem.
TopoDS_Shape read_brep_shape(const std::string& path, std::string& name, int& untransferred,
                             std::string* untransferred_types = nullptr,
                             bool* named_by_stem = nullptr);

// One face as load_brep converts it: its surface as OCCT's BRepBuilderAPI_NurbsConvert
// would make it (the same B-spline), its trims in that B-spline's (u, v), except that a
// reversed face's patch has u' = u_sum - u. Throws Standard_Failure or GeometryError when
// the face cannot be converted.
struct ConvertedFace {
  bool reversed = false;
  double u_sum = 0.0;
  RationalPatch patch;
  Trim trim;
  int missing_curves = 0;  // trim edges without a curve on the face (skipped)
};
ConvertedFace convert_face(const TopoDS_Face& face);
// convert_face's two ways: without NurbsConvert where the face's surface type allows and
// every trim point checks out on both surfaces (nothing returned otherwise), and by
// BRepBuilderAPI_NurbsConvert (docs/cad.md, "What a cold read costs").
std::optional<ConvertedFace> convert_face_directly(const TopoDS_Face& face);
ConvertedFace convert_face_by_nurbs_convert(const TopoDS_Face& face);

}  // namespace rbsim
