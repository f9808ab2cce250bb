// IGES 5.3 rational B-spline surfaces (entity 128) with their transformation matrices
// (entity 124) as root patches for the chip.
//
// File layout (fixed 80 columns): columns 73-80 hold the section letter (S, G, D, P, T)
// and the sequence number within the section. G: free-format global parameters whose
// fields 1 and 2 set the parameter and record delimiters (default ',' and ';'). D: two
// lines per entity, ten 8-column fields each; line 1 field 2 points at the entity's first
// P line and field 7 at a 124 transformation (its D sequence number, 0 = none); line 2
// field 4 is the P line count. P: columns 1-64 free-format data (reals may use D
// exponents: 1.0D0; strings are Hollerith nnH...), columns 66-72 the owning D sequence
// number. Compressed (C) and binary (B) files are rejected.
//
// Entity 128 parameters: K1 K2 M1 M2 PROP1..5, knots S (K1+M1+2 values), knots T
// (K2+M2+2), weights W(i,j), points X Y Z (i.e. u varies fastest: index i + j·(K1+1)),
// then U0 U1 V0 V1. Points are Cartesian with separate weights; order = degree + 1.
// The U0..U1 x V0..V1 domain must equal the knot domain (a sub-range would need trimming
// the patch; reported as unsupported). Every entity 128 becomes a patch whatever its status
// (surfaces of a B-rep are "physically dependent" on their faces but still the geometry).
//
// Transforms: the 124 chain of the surface's own D entry is applied (x' = R·x + T; a 124
// may point at a further 124, applied after it). Transforms of entities that reference a
// surface (e.g. a 408 instance) are not: those entities are skipped, and the warning says
// how many of them carry a transform. Other entities (trim curves, faces, colours, ...)
// are skipped with one warning "FILE: skipped N entities of types a, b, c". Errors:
// InputError "FILE:LINE: problem", LINE being the physical line of the offending text.
// STEP files are not read.
#pragma once

#include <string>
#include <vector>

#include "golden/patch.h"

namespace rbsim {

struct IgesSurfaces {
  std::vector<RationalPatch> patches;  // one per entity 128, in D section order
  std::vector<int> lines;              // physical line of each surface's D entry
  std::vector<int> d_numbers;          // D sequence number (DE pointer) of each surface
  int skipped_entities = 0;            // entities neither 128 nor 124
  // One line each, without the "rbsim: warning: " prefix.
  std::vector<std::string> warnings;
};

// The file's structure, checked before anything reads its entities (this parser or
// OpenCASCADE): every line at most 80 columns with its section letter in column 73 (LF or
// CRLF ends, trailing blank lines ignored), the sections in the order S, G, D, P, T with G,
// D and exactly one T line, sequence numbers (columns 74-80) 1, 2, 3, ... in each section,
// D entries in pairs whose parameter data (line 1 field 2, line 2 field 4) lies inside the
// P section with every one of its P lines pointing back at the entry (columns 66-72), and
// the T line's S, G, D and P counts equal to the sections' lengths. Throws InputError
// "FILE:LINE: problem" at the first bad line (a missing T section: the last line).
void check_iges_structure(const std::string& text, const std::string& source_name);

// Parses IGES text (after check_iges_structure); `source_name` names it in errors and warnings. Throws InputError,
// also when the file holds no entity 128.
IgesSurfaces parse_iges(const std::string& text, const std::string& source_name);
IgesSurfaces load_iges(const std::string& path);

}  // namespace rbsim
