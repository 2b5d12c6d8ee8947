#pragma once
// What one LiDAR beam returns: the physics behind SensorModel's realism keys, as pure functions
// so that the ray caster and the tests share one definition of the rule.
//
// Footprint. A beam is sampled by `rays` sub-rays: the centre one, carrying half the energy (a
// Gaussian beam puts half of its power inside its FWHM circle), and a ring of rays - 1 sub-rays on
// the FWHM circle, sharing the other half equally. Ring sub-ray k points at angle
// phi_k = 2 pi k / (rays - 1) from the beam's azimuth-increasing tangent u towards its elevation
// tangent v, leaves the sensor at (exit_diameter / 2) (cos phi u + sin phi v) and diverges by
// divergence_deg / 2; the footprint's radius at range t is footprint_radius(t).
//
// Signal. A sub-ray of weight w hitting a surface of reflectivity rho at range t and incidence
// theta brings back s = w rho cos(theta)^incidence_exponent / t^2 (an extended Lambertian target:
// the inverse-square law of the LiDAR equation); a beam whose sub-rays all hit one surface
// therefore has s = rho cos(theta)^e / t^2.
//
// Mixed pixels (resolve_footprint). Sub-ray hits are sorted by range and split into surfaces
// wherever consecutive ranges differ by more than surface_gap, unless both hits have the same label
// and lie within blend_distance (one surface seen at a slant, or trees and terrain: labels are what
// the rule must keep apart). Each surface has the signal-weighted
// mean range of its hits, the sum of their signals, and the label of its strongest hit. The strongest
// surface returns; every other surface within blend_distance of it in range blends in (their echoes
// overlap in one pulse): the range is then the signal-weighted mean of the blended surfaces, between
// them, and the signal their sum. Surfaces farther away are separate, weaker echoes, which a
// strongest-return sensor drops, so that the return is the nearer or the farther surface, whichever is
// stronger. A blended return takes the label of the blended surface nearest to it if that is within
// label_tolerance, else label 0: it floats in the air between the surfaces, on neither, and a
// segmenter cannot call it structure.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "trussseg/sim/sensor.hpp"

namespace trussseg {

/// One sub-ray of the footprint pattern: unit offset direction (cos phi, sin phi) in the (u, v)
/// tangent plane ((0, 0) for the centre ray) and its share of the beam's energy.
struct SubRay {
  Eigen::Vector2f offset = Eigen::Vector2f::Zero();
  float weight = 1.0f;
};

/// The pattern above: the centre ray first; one ray of weight 1 when the footprint is off.
std::vector<SubRay> footprint_pattern(const BeamFootprint& footprint);

/// Radius (m) of the footprint at range t: exit_diameter / 2 + t tan(divergence_deg / 2).
float footprint_radius(const BeamFootprint& footprint, float range);

/// s = weight x reflectivity x cos_incidence^incidence_exponent / range^2 (range in m).
/// Inline: the ray caster calls it for every return of a scan.
inline float return_signal(float weight, float reflectivity, float cos_incidence, float exponent, float range) {
  const float c = std::clamp(cos_incidence, 0.0f, 1.0f);
  const float shade = exponent == 1.0f ? c : std::pow(c, exponent);
  const float r = std::max(range, 1e-3f);
  return weight * reflectivity * shade / (r * r);
}

/// A sub-ray that hit something.
struct SubRayHit {
  float range = 0;
  float signal = 0;
  std::uint32_t label = 0;
};

struct BeamReturn {
  bool valid = false;     ///< false: no sub-ray hit anything
  float range = 0;        ///< before noise
  float signal = 0;
  std::uint32_t label = 0;
  int surfaces = 0;       ///< how many surfaces blended into it (1 = a clean return)
  bool floating = false;  ///< a blend lying on none of its surfaces (label 0 for that reason)
};

/// The mixed-pixel rule above. Reorders `hits` (sorts them by range).
BeamReturn resolve_footprint(const BeamFootprint& footprint, std::vector<SubRayHit>& hits);

/// Probability that a return of signal s is detected (Dropouts' formula, random_loss excluded);
/// 1 when dropouts are off.
float detection_probability(const Dropouts& dropouts, float signal);

/// The range noise sigma (m) of a return at `range` with signal s: the precision band's sigma scaled
/// by the apparent reflectivity s x range^2 (RangePrecision), or range_noise_sigma when the bands are off.
/// Inline: the ray caster calls it for every return of a scan.
inline float range_sigma(const SensorModel& sensor, float range, float signal) {
  const RangePrecision& p = sensor.precision;
  if (!p.enabled()) return sensor.range_noise_sigma;
  float sigma = p.bands.back().sigma;
  for (const auto& b : p.bands)
    if (range <= b.max_range) {
      sigma = b.sigma;
      break;
    }
  if (p.reflectivity_exponent != 0.0f) {
    const float apparent = signal * range * range;  // reflectivity x cos(incidence)^e of a full beam
    const float ratio = apparent > 0.0f ? p.reference_reflectivity / apparent : 1e6f;
    const float factor = p.reflectivity_exponent == 0.5f ? std::sqrt(ratio) : std::pow(ratio, p.reflectivity_exponent);
    sigma *= std::clamp(factor, 0.25f, 4.0f);
  }
  return sigma;
}

}  // namespace trussseg
