#pragma once
// The structure family: a randomised lattice structure from one seed, for scoring a method on
// every kind of truss rather than on the paper's two (docs/guide/evaluation.md, "The structure
// family").
//
// The seed modulo 9 picks the kind, so that any nine consecutive seeds hold each once:
//   0 orthogonal frame, 1 crossed (one brace per side-face cell), 2 X-braced frame,
//   3 Warren, 4 Pratt, 5 K bridge truss, 6 tapered tower, 7 X-braced tapered tower, 8 space frame.
// The rest is drawn from a stream of the seed: profile (box, tube, angle, I-beam, channel, each
// 1 in 5), bar width (0.05-0.30 m, log-uniform, to 5 mm), node spacing (1-3 m, to 0.1 m), node type
// (plain 1/2, ball 1/4, gusset plates 1/4; towers plain or ball), plates (a walkway 2 in 5, the
// bridges' deck 3 in 5, a roof 3 in 10 on frames and towers: label 0, see truss.hpp), and the
// overall size (frames 6-12 x 6-10 x 8-18 m, bridges 12-30 m long, 3-5 m wide, 2.5-5 m high,
// towers 4-8 m square at the base, 12-24 m high, taper 0.3-0.7, space frames 6-8 x 6-8 x 6-10 m).
// A pure function of the seed, the same on every machine.
#include <cstdint>

#include "trussseg/sim/truss.hpp"

namespace trussseg {

/// Kinds of family member, by seed % kFamilyKinds.
constexpr int kFamilyKinds = 9;

/// The member of the structure family drawn from `seed` (valid by validate_truss_params).
TrussParams draw_family_truss(std::uint64_t seed);

/// "ortho", "crossed", "xbraced", "warren", "pratt", "k", "tower", "xtower", "space": the kind of
/// draw_family_truss(seed).
const char* family_kind(std::uint64_t seed);

}  // namespace trussseg
