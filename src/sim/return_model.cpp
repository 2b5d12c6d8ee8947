#include "trussseg/sim/return_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace trussseg {

std::vector<SubRay> footprint_pattern(const BeamFootprint& fp) {
  if (!fp.enabled()) return {SubRay{}};
  std::vector<SubRay> out(static_cast<std::size_t>(fp.rays));
  out[0].weight = 0.5f;
  const int ring = fp.rays - 1;
  for (int k = 0; k < ring; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / ring;
    out[k + 1].offset = Eigen::Vector2f(float(std::cos(phi)), float(std::sin(phi)));
    out[k + 1].weight = 0.5f / float(ring);
  }
  return out;
}

float footprint_radius(const BeamFootprint& fp, float range) {
  return 0.5f * fp.exit_diameter + range * std::tan(0.5f * fp.divergence_deg * std::numbers::pi_v<float> / 180.0f);
}

BeamReturn resolve_footprint(const BeamFootprint& fp, std::vector<SubRayHit>& hits) {
  BeamReturn out;
  if (hits.empty()) return out;
  out.valid = true;
  if (hits.size() == 1) {
    out.range = hits[0].range;
    out.signal = hits[0].signal;
    out.label = hits[0].label;
    out.surfaces = 1;
    return out;
  }
  std::sort(hits.begin(), hits.end(), [](const SubRayHit& a, const SubRayHit& b) { return a.range < b.range; });
  struct Surface {
    double signal, moment;  // sum of s and of s x range
    float strongest;
    std::uint32_t label;
    float range() const { return signal > 0 ? float(moment / signal) : 0.0f; }
  };
  Surface surfaces[64];  // left uninitialised: each is set when it starts (this runs per edge beam)
  int n = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const float gap = i == 0 ? 0.0f : hits[i].range - hits[i - 1].range;
    const bool joins = i > 0 && (gap <= fp.surface_gap || (hits[i].label == hits[i - 1].label && gap <= fp.blend_distance));
    if (!joins && n < 64) surfaces[n++] = Surface{0.0, 0.0, -1.0f, 0u};
    Surface& s = surfaces[n - 1];
    s.signal += hits[i].signal;
    s.moment += double(hits[i].signal) * hits[i].range;
    if (hits[i].signal > s.strongest) {
      s.strongest = hits[i].signal;
      s.label = hits[i].label;
    }
  }
  int best = 0;
  for (int j = 1; j < n; ++j)
    if (surfaces[j].signal > surfaces[best].signal) best = j;  // ties: the nearer
  const float best_range = surfaces[best].range();
  double signal = 0, moment = 0;
  int blended = 0;
  for (int j = 0; j < n; ++j) {
    if (std::abs(surfaces[j].range() - best_range) > fp.blend_distance) continue;
    signal += surfaces[j].signal;
    moment += surfaces[j].moment;
    ++blended;
  }
  out.range = signal > 0 ? float(moment / signal) : best_range;
  out.signal = float(signal);
  out.surfaces = blended;
  out.label = surfaces[best].label;
  if (blended > 1) {
    int nearest = -1;
    float gap = 0;
    for (int j = 0; j < n; ++j) {
      if (std::abs(surfaces[j].range() - best_range) > fp.blend_distance) continue;
      const float d = std::abs(surfaces[j].range() - out.range);
      if (nearest < 0 || d < gap) {
        nearest = j;
        gap = d;
      }
    }
    out.floating = gap > fp.label_tolerance;
    out.label = out.floating ? 0 : surfaces[nearest].label;
  }
  return out;
}

float detection_probability(const Dropouts& d, float signal) {
  if (!d.enabled) return 1.0f;
  if (!(signal > 0.0f)) return 0.0f;
  // The range at which a reference target would bring back this signal, in reference ranges.
  const float x = std::sqrt(d.reference_reflectivity / signal) / d.reference_range;
  const float x50 = 1.0f + 0.5f * d.width;
  const float scale = 0.5f * d.width / std::log(d.reference_probability / (1.0f - d.reference_probability));
  return 1.0f / (1.0f + std::exp((x - x50) / scale));
}

}  // namespace trussseg
