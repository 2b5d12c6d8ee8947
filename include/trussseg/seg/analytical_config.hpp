#pragma once
// Every parameter of the analytical segmenter (paper §5), with the paper's presets (Table 3) and
// the project's improved mode. The stages' own configs are embedded (ransac, normals,
// region_growing, cluster_check, density_filter): the segmenter hands them on as they are. Every
// tunable field has one YAML key (analytical_config_fields() below; the flat names users' files
// have always used, e.g. ransac_threshold for ransac.distance_threshold); configs/analytical/<mode>.yaml
// holds each preset and default.yaml documents every key (YAML: config/analytical_config_yaml.hpp).
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "trussseg/core/no_return.hpp"
#include "trussseg/seg/cluster_checks.hpp"
#include "trussseg/seg/density_filter.hpp"
#include "trussseg/seg/mixed_pixels.hpp"
#include "trussseg/seg/normals.hpp"
#include "trussseg/seg/range_smoothing.hpp"
#include "trussseg/seg/ransac_plane.hpp"
#include "trussseg/seg/region_growing.hpp"

namespace trussseg {

/// The presets: the paper's seven (Table 3) and the project's improved mode. Parsed from their
/// names once, at the edge (YAML, CLI, Python, ROS), never by the segmenter.
enum class AnalyticalMode : std::uint8_t {
  Ratio,
  Magnitude,
  Hybrid,
  WoFine,
  WoCoarseRatio,
  WoCoarseMagnitude,
  WoCoarseHybrid,
  Improved,
};
/// "ratio", "wocoarse_hybrid", "improved", ...
const char* to_string(AnalyticalMode mode);
/// InputError "mode: unknown analytical mode 'x' (expected one of ...)" if the name is not a preset.
AnalyticalMode parse_analytical_mode(std::string_view name);

struct AnalyticalConfig {
  /// Preset this config was built from (default improved). Only a name: the segmenter reads the
  /// fields below, so changing `mode` alone changes nothing; to switch presets, start from
  /// analytical_config_for_mode(mode) (or a YAML `mode:` key, which does that).
  AnalyticalMode mode = AnalyticalMode::Improved;

  /// Which points are no returns (core/no_return.hpp): they take part in no stage and end as
  /// background. A sensor convention, not a tunable: set by the front end's option (--no-return,
  /// ~no_return, no_return=), not a YAML key. Auto: NaN, and points at exactly the origin.
  NoReturn no_return = NoReturn::Auto;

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
  // docs/results/peer-rs-seg.md); the defaults here are those of the paper's derivation that the project
  // used before (ratio = bar width / slab, magnitude = slab), kept for configs that name no mode.
  float voxel_leaf = 0.1f;  ///< voxel side for the RANSAC input (m). Paper modes: 0.15
  /// The support plane (ransac_plane.hpp). YAML keys: ransac_threshold = distance_threshold
  /// (inlier distance, and the ground slab's half-thickness; default 0.5 m, paper modes 0.8),
  /// ransac_iterations (1000), ransac_seed (42), ransac_score_sample (0 = all voxels), ransac_refine.
  RansacPlaneConfig ransac;
  /// Then move the plane onto the densest layer of the slab (ransac_plane.hpp: undoes the drift of
  /// the consensus plane towards the structure). Improved mode only; the paper has no such step.
  bool plane_to_densest_layer = false;

  // ---- fine step: normals and region growing
  /// Normals' neighbourhoods (normals.hpp). YAML keys: normals_k = k (neighbours for normals and
  /// region growing, point included; 10), normals_window = window (organized input: half-size of
  /// the pixel window; 3), normals_max_distance = max_distance (organized: farthest window
  /// neighbour, 0.5 m), normals_window_candidates = window_candidates (organized: search only this
  /// many angularly nearest pixels of the window; 0 = the whole window, as the paper's exact k
  /// nearest). viewpoint and wrap_columns keep their defaults (sensor at the origin, 360 deg scans).
  NormalsConfig normals;
  /// Normals from neighbourhoods over every point, not only over the fine step's domain (the
  /// coarse ground): the paper authors' code estimates PCL normals on the whole cloud, so a ground
  /// point next to a bar foot gets a normal tilted by the bar. Region growing stays in the domain.
  bool normals_whole_cloud = false;
  /// Neighbours (point included) for region growing, searched within the domain; 0 = the normals'
  /// lists (normals.k). The authors' code: 20 with the coarse step, 10 without (normals 30).
  int rg_k = 0;
  /// Region growing (region_growing.hpp). YAML keys: rg_seed_normal = compare_with_seed (test each
  /// candidate against the region's seed normal: PCL smooth mode off, the authors' code),
  /// rg_smoothness_deg (5 deg), rg_curvature_threshold (0.05: above it points join but do not
  /// propagate), rg_min_cluster_size (10), rg_max_cluster_size (1000000): regions outside are dropped.
  RegionGrowingConfig region_growing;

  // ---- fine step: region test
  /// cluster_checks.hpp. YAML keys: cluster_check = check (ratio | magnitude | hybrid),
  /// ratio_threshold = max_ratio (accept if λ1/λ2 <= this; 0.3, paper modes 0.3, wocoarse 0.075),
  /// magnitude_threshold = max_extent (accept if main-axis extent < this; 0.5 m, paper modes 1.4,
  /// wocoarse 2).
  ClusterCheckConfig cluster_check;

  // ---- density filter
  /// density_filter.hpp. YAML keys: density_radius = radius (0.25 m), density_min_neighbours =
  /// min_neighbours (other structure points, any points with count_all, needed within the radius;
  /// 10), density_reference_range = reference_range (range-aware threshold beyond this range; 0 =
  /// fixed, the paper), density_min_floor = min_floor (lowest count far away, range-aware only; 2),
  /// density_count_all = count_all (count every point, ground included: PCL's
  /// RadiusOutlierRemoval, the authors' code). The sensor stays at the origin.
  DensityFilterConfig density_filter;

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
  /// Drop connected groups of structure points whose regions that cannot be bar faces (trees:
  /// trunk plus broad canopy facets) cover more surface (returns weighted by squared range) than
  /// their bar faces. See analytical.cpp.
  bool component_filter = true;
  /// Points in no region lying within this distance (m) of the support plane are background
  /// before the neighbour vote (0 = off). Next to a bar's foot a ground point's neighbourhood
  /// straddles ground and bar, so it joins no region and the vote would call it structure.
  float ground_snap = 0.0f;
  /// Organized input: before every stage, drop the mixed pixels of the range image (returns that
  /// float between a bar's edge and what lies behind it; seg/mixed_pixels.hpp): they join no
  /// neighbourhood and are background. The mixed_* keys are mixed_pixels' fields.
  bool mixed_pixel_filter = false;
  MixedPixelConfig mixed_pixels;  ///< the mixed_* keys
  /// Organized input: normals from range-smoothed positions (seg/range_smoothing.hpp): each point
  /// moved along its ray to the mean range of the symmetric window pairs that continue a smooth
  /// surface through it, on the full image before row_step picks rows, mixed pixels left out. A
  /// real sensor's range noise scatters the normals of close bar faces. Every other stage reads
  /// the measured points. YAML keys: smooth_window = window (half-size in pixels; 0 = off, the
  /// default), smooth_tolerance = tolerance (m), smooth_range_tolerance = range_tolerance (m per m).
  RangeSmoothingConfig range_smoothing{.window = 0};

  // The improved mode's geometric constants (fixed numbers in analytical.cpp before; these
  // defaults are those numbers, so every decision is as it was).
  /// A line-like point (linear_max) whose line rises out of the support plane, |cos| of the line
  /// with the plane's normal above this (0.5: more than 30 deg), is a bar seen one pixel wide and
  /// votes structure; a flatter one is a far scan ring of the ground and keeps the coarse decision.
  float line_min_rise = 0.5f;
  /// A region lies parallel to the support plane when |cos| of its normal with the plane's normal
  /// is above this (0.906 = cos 25 deg): with coplanar_tolerance it is support, and with
  /// ground_like_slab_factor it is exempt from support_min_fill.
  float parallel_min_cos = 0.906f;
  /// A parallel region whose centroid lies within this many ransac_threshold of the plane lies
  /// like the ground: exempt from support_min_fill (far ground is sparse because the scan rings
  /// spread apart, not because it has holes).
  float ground_like_slab_factor = 2.0f;
  /// Neighbour vote: an undecided point lies like the support when |cos| of its normal with the
  /// plane's normal is above this (0.9, about 26 deg) and it lies within vote_ground_factor x
  /// coplanar_tolerance of the plane; then the majority of its decided neighbours decides, else
  /// one bar-face neighbour makes it structure (a bar edge, whose neighbourhood straddles two faces).
  float vote_parallel_min_cos = 0.9f;
  float vote_ground_factor = 2.0f;  ///< see vote_parallel_min_cos
  /// Cell side (m) of the grid on which support_min_fill measures a region's filled fraction.
  float fill_cell = 0.3f;
  /// A broad region that fails support_min_fill is support all the same when at least this
  /// fraction of its occupied fill cells have all eight neighbours occupied: a plate (walkway,
  /// roof) whose rectangle the bars' shadows or the view leave part empty (0 = off).
  float support_min_interior = 0.0f;

  bool operator==(const AnalyticalConfig&) const = default;
};

/// The presets, paper order first: ratio, magnitude, hybrid, wofine, wocoarse_ratio,
/// wocoarse_magnitude, wocoarse_hybrid, improved.
std::vector<std::string> analytical_mode_names();
/// Paper defaults for the seven paper modes; the tuned improved mode.
AnalyticalConfig analytical_config_for_mode(AnalyticalMode mode);
/// The same by name (parse_analytical_mode): InputError if unknown.
AnalyticalConfig analytical_config_for_mode(std::string_view mode);
/// InputError naming the key of the first nonsense value.
void validate(const AnalyticalConfig& config);

/// One tunable field of AnalyticalConfig under its key (the YAML key, `tune --parameters`): a
/// reference to the field in a given config, and one line of documentation. One table serves the
/// YAML parser and dump and `tune`, so that a new field needs one row, not three edits.
struct AnalyticalConfigField {
  template <class T>
  using Ref = T& (*)(AnalyticalConfig&);
  const char* key;
  std::variant<Ref<bool>, Ref<int>, Ref<float>, Ref<std::uint64_t>, Ref<ClusterCheck>> ref;
  const char* doc;
};
/// Every field but `mode`, in the order of configs/analytical/default.yaml.
const std::vector<AnalyticalConfigField>& analytical_config_fields();
/// The row of `key`, nullptr if there is none.
const AnalyticalConfigField* find_analytical_config_field(std::string_view key);

}  // namespace trussseg
