#pragma once
// Instance segmentation of bar faces: a scan's structure points (any method's mask) split into
// planar faces, each fitted (face.hpp), and the faces grouped into bars (bar_grouping.hpp).
//
// Steps, all linear in the structure points:
//  0. organized input: ranges smoothed among the structure points (the fit uses them too);
//  1. normals of the structure points alone (so a bar's edge is not bent by the ground behind it);
//  2. region growing on them (region_growing.hpp): smooth surfaces, stopped at bar edges; then
//     touching regions that one plane fits as well as each joined (noise cuts a face into pieces);
//  3. coplanar faces of different bars split apart. In a lattice the faces of the bars meeting at
//     a node lie in one plane (a vertical bar's face continues into the faces of the horizontal bars
//     beside it and of the vertical bar above), so one smooth region is a cross or a T of strips.
//     The region is rasterized in its plane; a cell whose runs across both in-plane directions are
//     longer than a strip is wide is a junction; the strips between junctions are the faces, and
//     junction cells go to the strip they touch first;
//  4. every structure point goes to the touching face whose plane is nearest: edge points that
//     region growing left out (normals straddling two faces) or gave to the face round the corner;
//  5. faces refitted, then grouped into bars through the faces that touch.
// What it adds to a learned mask: a learned method gives points only; steps 1-5 are the whole of
// the instance step for it. The analytical method's own regions are grown on the ground-removed
// scan with other settings, so the same steps run on its mask too: one code path for every mask.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "trussseg/faces/bar_grouping.hpp"
#include "trussseg/faces/face.hpp"
#include "trussseg/seg/normals.hpp"
#include "trussseg/seg/range_smoothing.hpp"
#include "trussseg/seg/region_growing.hpp"

namespace trussseg {

struct FaceInstancesConfig {
  /// Organized input: ranges smoothed along the beams first, among structure points only
  /// (range_smoothing.hpp). The OS1-128's 1.5 cm range noise is a tenth of a bar face's width, and
  /// scatters normals and the fitted width otherwise. window = 0: off.
  RangeSmoothingConfig smoothing;
  /// Normals of the structure points: the analytical method's k and window; neighbours at most
  /// 0.15 m away, a bar width, so that a neighbourhood does not reach the next bar.
  NormalsConfig normals{.k = 10, .window = 3, .max_distance = 0.15f};
  /// Region growing: 20 deg between neighbouring normals keeps a face with the OS1-128's noise in
  /// fewer pieces (8 deg: 10 points fewer faces matched on validation); the curvature stop keeps it
  /// from turning round a box's edge.
  RegionGrowingConfig growing{.smoothness_deg = 20.0f, .curvature_threshold = 0.05f, .min_cluster_size = 10};
  /// Step 2b: touching regions whose planes are within merge_angle_deg and whose union's plane
  /// misses its points by at most merge_residual_ratio x the worse of the two, plus
  /// merge_distance (m, RMS), are one surface.
  float merge_angle_deg = 30.0f;
  float merge_residual_ratio = 1.3f;
  float merge_distance = 0.003f;
  /// Step 3: split coplanar strips at junctions.
  bool split_junctions = true;
  /// A run longer than this x the region's strip width crosses another strip.
  float junction_ratio = 1.8f;
  /// Step 4: a left-out point joins a touching face whose plane is this close (m). One pass: more
  /// passes carry a face's plane over the next face's edge rows (wider widths on validation).
  float attach_distance = 0.02f;
  int attach_passes = 1;
  /// Faces with fewer points are dropped (their points get face -1).
  int min_face_points = 10;
  /// The fit of each face (the width's footprint correction).
  FaceFitConfig fit;
  /// Fit the faces to the smoothed points (step 0) instead of the measured ones.
  bool fit_smoothed = true;
  /// A face whose points' normals lie on average farther than this from its plane's normal (deg)
  /// is Curved: a tube's seen half spreads them by ~45; a flat face's noise and its edge rows
  /// (normals blended with the next face's) mostly stay below 25, but 8 % of the faces of a
  /// 10-scan validation map of box bars still come out Curved (small ones, mostly edges).
  float curved_normal_deg = 25.0f;
  BarGroupingConfig bars;
  /// Organized input in a staggered Ouster order (core/stagger.hpp): its rows' column shifts. The
  /// faces are found on the destaggered grid, the per-point ids returned in the input's order.
  /// Empty: the input is destaggered.
  std::vector<int> pixel_shift_by_row;
};

struct FaceInstances {
  std::vector<std::int32_t> face;  ///< per point: index into faces, -1 = no face (not structure, or left out)
  std::vector<std::int32_t> bar;   ///< per point: index into bars, -1 = none
  std::vector<Face> faces;
  std::vector<BarInstance> bars;
};

/// `mask[i] != 0` marks structure points (empty: every finite point). Organized input
/// (width x height == points.size(), height > 1) uses range-image neighbourhoods, anything else a
/// k-d tree. Normals face `config.normals.viewpoint` (the sensor). Throws InputError for a mask of
/// another size or a bad config.
FaceInstances segment_faces(std::span<const Eigen::Vector3f> points, std::span<const std::uint8_t> mask, int width,
                            int height, const FaceInstancesConfig& config = {});

}  // namespace trussseg
