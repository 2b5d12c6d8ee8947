#pragma once
// Region growing on normals with PCL RegionGrowing semantics (smooth mode, curvature test on):
//  - seeds are taken in order of increasing curvature;
//  - a neighbour (from the k-nearest lists) joins the region if the angle between its normal and the
//    current point's normal (or the seed's, compare_with_seed: PCL's smooth mode off) is below the
//    smoothness threshold (unsigned: |n1.n2| > cos θ);
//  - it is itself grown from (becomes a seed) only if its curvature is below the curvature threshold;
//  - regions whose size lies outside [min_cluster_size, max_cluster_size] are dropped; their points
//    stay consumed, as in PCL, so they are not re-grown into a neighbouring region.
// Points without a finite normal never join a region.
#include <cstdint>
#include <span>
#include <vector>

#include "trussseg/seg/neighbourhood.hpp"
#include "trussseg/seg/normals.hpp"

namespace trussseg {

struct RegionGrowingConfig {
  /// Max angle between neighbouring normals inside a region (deg). PCL tutorial value 3 deg assumes
  /// noise-free normals; 8 mm range noise with k = 10 scatters ground normals by a few degrees, so
  /// the paper-mode default is 5 deg.
  float smoothness_deg = 5.0f;
  /// Points with curvature above this still join but do not propagate (PCL tutorial: 1.0). 0.05 stops
  /// growth at bar edges and at the foot of bars, where neighbourhoods straddle two faces.
  float curvature_threshold = 0.05f;
  /// Regions smaller than this are dropped (points). 10: a bar face stub seen from 10 m still has
  /// dozens of returns; fewer is noise.
  int min_cluster_size = 10;
  /// Regions larger than this are dropped (points). Effectively unbounded, like PCL's default.
  int max_cluster_size = 1000000;
  /// Test a candidate's normal against the normal of the region's seed instead of the point it is
  /// reached from: PCL's setSmoothModeFlag(false), which the paper authors' code uses. A region
  /// then cannot bend more than the smoothness angle away from its seed.
  bool compare_with_seed = false;

  bool operator==(const RegionGrowingConfig&) const = default;
};

struct Regions {
  std::vector<std::int32_t> label;                ///< per point: index into clusters, or -1
  std::vector<std::vector<std::int32_t>> clusters;  ///< point indices of each kept region
};

/// Throws InputError for a negative angle or curvature threshold or inconsistent sizes.
Regions grow_regions(const Normals& normals, const NeighbourLists& neighbours, const RegionGrowingConfig& config = {});

}  // namespace trussseg
