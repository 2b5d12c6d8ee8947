#include "trussseg/sim/truss_family.hpp"

#include <algorithm>
#include <cmath>

#include "trussseg/sim/random.hpp"

namespace trussseg {

namespace {

constexpr const char* kKinds[kFamilyKinds] = {"ortho", "crossed", "xbraced", "warren", "pratt",
                                              "k",     "tower",   "xtower",  "space"};

float round_to(double v, double step) { return float(std::round(v / step) * step); }

int cells_of(double size, float bar_length) { return std::max(1, int(std::lround(size / bar_length))); }

}  // namespace

const char* family_kind(std::uint64_t seed) { return kKinds[seed % kFamilyKinds]; }

TrussParams draw_family_truss(std::uint64_t seed) {
  const int kind = int(seed % kFamilyKinds);
  Rng rng(derive_seed(seed, 10));
  TrussParams p;
  p.labels = LabelMode::Face;
  const BarProfile profiles[] = {BarProfile::Box, BarProfile::Tube, BarProfile::Angle, BarProfile::IBeam,
                                 BarProfile::Channel};
  p.section.profile = profiles[rng.uniform_int(0, 4)];
  p.section.width = std::clamp(round_to(std::exp(rng.uniform(std::log(0.05), std::log(0.30))), 0.005), 0.05f, 0.30f);
  p.bar_length = round_to(rng.uniform(1.0, 3.0), 0.1);
  // Open profiles: plates of 8 % of the width, at least 6 mm (rolled sections' proportions).
  p.section.thickness = std::max(0.006f, round_to(0.08 * p.section.width, 0.001));
  const double node_draw = rng.uniform();
  const bool tower = kind == 6 || kind == 7;
  const bool bridge = kind >= 3 && kind <= 5;
  p.nodes = node_draw < 0.5 ? NodeType::Plain : node_draw < 0.75 || tower ? NodeType::Ball : NodeType::Gusset;
  p.gusset_size = std::min(3.0f, 0.5f * p.bar_length / p.section.width);
  const double plate_draw = rng.uniform(), roof_draw = rng.uniform(), level_draw = rng.uniform();
  const float L = p.bar_length;
  switch (kind) {
    case 0: case 1: case 2: case 8: {
      p.layout = kind == 0 ? TrussLayout::Orthogonal : kind == 8 ? TrussLayout::Space : TrussLayout::Crossed;
      p.braces = kind == 2 ? BraceStyle::X : BraceStyle::Single;
      const double sx = kind == 8 ? rng.uniform(6, 8) : rng.uniform(6, 12);
      const double sy = kind == 8 ? rng.uniform(6, 8) : rng.uniform(6, 10);
      const double sz = kind == 8 ? rng.uniform(6, 10) : rng.uniform(8, 18);
      p.cells = {cells_of(sx, L), cells_of(sy, L), cells_of(sz, L)};
      break;
    }
    case 3: case 4: case 5: {
      p.layout = kind == 3 ? TrussLayout::Warren : kind == 4 ? TrussLayout::Pratt : TrussLayout::KTruss;
      p.cells = {cells_of(rng.uniform(12, 30), L), cells_of(rng.uniform(3, 5), L), cells_of(rng.uniform(2.5, 5), L)};
      break;
    }
    default: {
      p.layout = TrussLayout::Tower;
      p.braces = kind == 7 ? BraceStyle::X : BraceStyle::Single;
      const float base = round_to(rng.uniform(4, 8), 0.1);
      p.tower_base = {base, base};
      p.tower_taper = round_to(rng.uniform(0.3, 0.7), 0.05);
      // The top must stay wider than twice the bar width (validate_truss_params).
      p.tower_taper = std::max(p.tower_taper, round_to(3 * p.section.width / base + 0.05, 0.05));
      p.cells = {1, 1, cells_of(rng.uniform(12, 24), L)};
    }
  }
  const int nz = p.cells.z();
  if (bridge) {
    if (plate_draw < 0.6) p.walkway_level = 0;  // the deck, on the bottom cross beams
  } else {
    if (plate_draw < 0.4) p.walkway_level = std::clamp(1 + int(level_draw * nz), 1, nz);
    p.roof = roof_draw < 0.3;
  }
  if (p.walkway_level == nz && p.roof) p.walkway_level = -1;  // the roof covers it
  validate_truss_params(p, "structure family seed " + std::to_string(seed));
  return p;
}

}  // namespace trussseg
