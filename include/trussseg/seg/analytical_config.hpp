#pragma once
// Every parameter of the analytical segmenter (paper §5), with the paper's presets (Table 3) and
// the project's improved mode. One YAML key per field, same name; configs/analytical/<mode>.yaml
// holds each preset and default.yaml documents every key (YAML: config/analytical_config_yaml.hpp).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace trussseg {

struct AnalyticalConfig {
  /// Preset this config was built from: ratio, magnitude, hybrid, wofine, wocoarse_ratio,
  /// wocoarse_magnitude, wocoarse_hybrid (paper, Table 3) or improved (default). Only a name: the
  /// segmenter reads the fields below, so changing `mode` alone changes nothing; to switch
  /// presets, start from analytical_config_for_mode(name) (or a YAML `mode:` key, which does that).
  std::string mode = "improved";

  // ---- stages
  bool coarse = true;   ///< voxel grid + RANSAC support plane; points off the plane are structure
  bool fine = true;     ///< region growing over the coarse ground (or the whole cloud without coarse)
  bool density = true;  ///< radius outlier removal of the structure points

  /// Organized input: segment every row_step-th row of the range image only, then give each row
  /// between the decision of its nearest segmented pixel (analytical.cpp). An OS1-128's rows are
  /// twice as close as its columns (0.35 deg against 0.7 deg); every second row leaves a square
  /// grid and halves every stage's work. 1 = every row (the paper).
  int row_step = 1;

  // ---- coarse step
  // "Paper modes" below: the values of the authors' implementation (analytical_config.cpp,
  // docs/peer-rs-seg.md); the defaults here are those of the paper's derivation that the project
  // used before (ratio = bar width / slab, magnitude = slab), kept for configs that name no mode.
  float voxel_leaf = 0.1f;         ///< voxel side for the RANSAC input (m). Paper modes: 0.15
  float ransac_threshold = 0.5f;   ///< inlier distance to the plane and ground slab half-thickness (m). Paper modes: 0.8
  int ransac_iterations = 1000;    ///< hypotheses (fixed count for repeatable cost)
  std::uint64_t ransac_seed = 42;  ///< sampler seed: same seed, same plane
  int ransac_score_sample = 0;     ///< score hypotheses on at most this many voxels (0 = all)
  bool ransac_refine = true;       ///< least-squares refit on the inliers (PCL optimize coefficients)
  /// Then move the plane onto the densest layer of the slab (ransac_plane.hpp: undoes the drift of
  /// the consensus plane towards the structure). Improved mode only; the paper has no such step.
  bool plane_to_densest_layer = false;

  // ---- fine step: normals and region growing
  int normals_k = 10;                ///< neighbours for normals and region growing (point included)
  int normals_window = 3;            ///< organized input: half-size of the pixel window (pixels)
  float normals_max_distance = 0.5f; ///< organized input: farthest window neighbour (m)
  /// Organized input: search only this many angularly nearest pixels of the window (0 = the whole
  /// window, as the paper's exact k nearest); see RangeImageWindow::max_candidates.
  int normals_window_candidates = 0;
  /// Normals from neighbourhoods over every point, not only over the fine step's domain (the
  /// coarse ground): the paper authors' code estimates PCL normals on the whole cloud, so a ground
  /// point next to a bar foot gets a normal tilted by the bar. Region growing stays in the domain.
  bool normals_whole_cloud = false;
  /// Neighbours (point included) for region growing, searched within the domain; 0 = the normals'
  /// lists (normals_k). The authors' code: 20 with the coarse step, 10 without (normals 30).
  int rg_k = 0;
  /// Region growing tests each candidate's normal against the region's seed normal, not against
  /// the point it grows from (PCL smooth mode off, as in the authors' code).
  bool rg_seed_normal = false;
  float rg_smoothness_deg = 5.0f;    ///< max normal angle between neighbours in a region (deg)
  float rg_curvature_threshold = 0.05f;  ///< points above this curvature join but do not propagate
  int rg_min_cluster_size = 10;      ///< smaller regions are dropped (points)
  int rg_max_cluster_size = 1000000; ///< larger regions are dropped (points)

  // ---- fine step: region test
  std::string cluster_check = "hybrid";  ///< ratio | magnitude | hybrid
  float ratio_threshold = 0.3f;          ///< accept if λ1/λ2 <= this. Paper modes: 0.3 (wocoarse 0.075)
  float magnitude_threshold = 0.5f;      ///< accept if main-axis extent < this (m). Paper modes: 1.4 (wocoarse 2)

  // ---- density filter
  float density_radius = 0.25f;        ///< (m). Paper modes: 0.25
  int density_min_neighbours = 10;     ///< other structure points (any points, density_count_all) needed within the radius. Paper modes: 10
  float density_reference_range = 0;   ///< range-aware threshold beyond this range (m); 0 = fixed (paper)
  int density_min_floor = 2;           ///< lowest required count far away (range-aware only)
  /// Count every point within the radius, ground included, not only structure points (PCL's
  /// RadiusOutlierRemoval searches the whole cloud: the authors' code).
  bool density_count_all = false;

  // ---- improved mode (see analytical.hpp for the reasoning)
  /// Decide per region instead of per coarse slab: bar-like regions are structure wherever they
  /// are, broad regions (any large plane: ground, walls) are support, scattered points (canopy)
  /// follow their neighbours. false = the paper's pipeline.
  bool shape_classifier = false;
  float bar_max_width = 0.45f;     ///< regions wider than this (m, 2·sqrt(3 λ1)) are not bar faces
  float support_min_width = 1.0f;  ///< regions at least this wide (m) and planar are support surfaces
  /// ... if they also fill this fraction of their bounding rectangle (0.3 m cells); 0 = no test.
  /// A lattice face whose coplanar bar faces merged into one region fills about a quarter.
  float support_min_fill = 0.0f;
  float planarity_max = 0.02f;     ///< bar faces: sqrt(λ0) below this (m); the canopy is not planar
  int vote_rounds = 2;             ///< label propagation rounds for points outside any region
  /// Points whose neighbourhood has λ1/λ2 below this lie on a line (a far scan ring, a bar one
  /// pixel wide): their normal is arbitrary, so they join no region and keep the coarse decision.
  float linear_max = 0.05f;
  /// A region parallel to the support plane (normals within 25 deg) whose centroid lies within this
  /// distance of it (m) is part of the support, however narrow: occlusion shadows of the bars cut
  /// the ground into strips that are as narrow as bar faces. The lowest bar top faces lie a bar
  /// width (>= 0.08 m) above the ground, so 0.05 m keeps them.
  float coplanar_tolerance = 0.05f;
  /// Drop connected groups of structure points dominated by regions that cannot be bar faces
  /// (trees: trunk plus broad canopy facets). See analytical.cpp.
  bool component_filter = true;
  /// Points in no region lying within this distance (m) of the support plane are background
  /// before the neighbour vote (0 = off). Next to a bar's foot a ground point's neighbourhood
  /// straddles ground and bar, so it joins no region and the vote would call it structure.
  float ground_snap = 0.0f;
  /// Organized input: before every stage, drop the mixed pixels of the range image (returns that
  /// float between a bar's edge and what lies behind it; seg/mixed_pixels.hpp): they join no
  /// neighbourhood and are background. The mixed_* keys are MixedPixelConfig's fields.
  bool mixed_pixel_filter = false;
  float mixed_min_step = 0.08f;     ///< both range steps around a mixed pixel exceed this (m) ...
  float mixed_range_step = 0.005f;  ///< ... plus this times its range (m per m)
  float mixed_flat_ratio = 0.5f;    ///< a side is flat where the next step is below this fraction
  float mixed_max_gap = 0.6f;       ///< the two neighbours lie at most this far apart in range (m)

  bool operator==(const AnalyticalConfig&) const = default;
};

/// The presets, paper order first: ratio, magnitude, hybrid, wofine, wocoarse_ratio,
/// wocoarse_magnitude, wocoarse_hybrid, improved.
std::vector<std::string> analytical_mode_names();
/// Paper defaults for the seven paper modes; the tuned improved mode. InputError if unknown.
AnalyticalConfig analytical_config_for_mode(std::string_view mode);
/// InputError naming the key of the first nonsense value.
void validate(const AnalyticalConfig& config);

}  // namespace trussseg
