#include "trussseg/seg/analytical_config.hpp"

#include <cmath>

#include "trussseg/core/error.hpp"
#include "trussseg/seg/cluster_checks.hpp"

namespace trussseg {
namespace {

AnalyticalConfig paper_base() {
  AnalyticalConfig c;
  c.shape_classifier = false;
  return c;
}

/// The seven paper modes as the paper's authors run them: the parameters of their published
/// implementation (config/config.yaml of github.com/Urwik/rs_seg_methods, and the values its code
/// fixes where the config has none), checked decision by decision against it (docs/results/peer-rs-seg.md).
void authors_parameters(AnalyticalConfig& c) {
  c.voxel_leaf = 0.15f;                 // VOXEL_SIZE
  c.ransac.distance_threshold = 0.8f;   // SAC_THRESHOLD: RANSAC inliers and the ground slab
  c.ransac.iterations = 1000;
  c.normals.k = 30;                     // REGROW.normals.knn, over the whole cloud
  c.normals_whole_cloud = true;
  c.region_growing.compare_with_seed = true;   // PCL smooth mode off
  c.region_growing.curvature_threshold = 1.0f;  // curvature_th: above any PCA curvature (<= 1/3), so no stop
  if (c.coarse) {
    c.rg_k = 20;                                // REGROW.num_neighbors
    c.region_growing.smoothness_deg = 25;       // REGROW.smoothness
    c.region_growing.min_cluster_size = 15;
    c.cluster_check.max_ratio = 0.3f;           // RAT_TH
    c.cluster_check.max_extent = 1.4f;          // MAG_TH
  } else {
    // Without the coarse step the code grows regions over the whole cloud with fixed values and
    // derives the thresholds from the node size: ratio NODE_WIDTH / NODE_LENGTH = 0.15 / 2,
    // magnitude NODE_LENGTH = 2 m.
    c.rg_k = 10;
    c.region_growing.smoothness_deg = 10;
    c.region_growing.min_cluster_size = 50;
    c.region_growing.max_cluster_size = 25000;
    c.cluster_check.max_ratio = 0.075f;
    c.cluster_check.max_extent = 2.0f;
  }
  c.density_filter.radius = 0.25f;       // DENSITY.radius
  c.density_filter.min_neighbours = 10;  // DENSITY.threshold
  c.density_filter.count_all = true;     // PCL RadiusOutlierRemoval searches the whole cloud
}

}  // namespace

namespace {
constexpr AnalyticalMode kModes[] = {AnalyticalMode::Ratio,          AnalyticalMode::Magnitude,
                                     AnalyticalMode::Hybrid,         AnalyticalMode::WoFine,
                                     AnalyticalMode::WoCoarseRatio,  AnalyticalMode::WoCoarseMagnitude,
                                     AnalyticalMode::WoCoarseHybrid, AnalyticalMode::Improved};
}  // namespace

const char* to_string(AnalyticalMode mode) {
  switch (mode) {
    case AnalyticalMode::Ratio: return "ratio";
    case AnalyticalMode::Magnitude: return "magnitude";
    case AnalyticalMode::Hybrid: return "hybrid";
    case AnalyticalMode::WoFine: return "wofine";
    case AnalyticalMode::WoCoarseRatio: return "wocoarse_ratio";
    case AnalyticalMode::WoCoarseMagnitude: return "wocoarse_magnitude";
    case AnalyticalMode::WoCoarseHybrid: return "wocoarse_hybrid";
    case AnalyticalMode::Improved: return "improved";
  }
  return "?";  // only a value cast from outside the enumerators
}

std::vector<std::string> analytical_mode_names() {
  std::vector<std::string> names;
  for (AnalyticalMode m : kModes) names.emplace_back(to_string(m));
  return names;
}

AnalyticalMode parse_analytical_mode(std::string_view name) {
  for (AnalyticalMode m : kModes)
    if (name == to_string(m)) return m;
  std::string names;
  for (const auto& n : analytical_mode_names()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("mode: unknown analytical mode '" + std::string(name) + "' (expected one of " + names + ")");
}

AnalyticalConfig analytical_config_for_mode(std::string_view mode) {
  return analytical_config_for_mode(parse_analytical_mode(mode));
}

AnalyticalConfig analytical_config_for_mode(AnalyticalMode mode) {
  AnalyticalConfig c = paper_base();
  c.mode = mode;
  switch (mode) {
    case AnalyticalMode::Ratio: c.cluster_check.check = ClusterCheck::Ratio; break;
    case AnalyticalMode::Magnitude: c.cluster_check.check = ClusterCheck::Magnitude; break;
    case AnalyticalMode::Hybrid: c.cluster_check.check = ClusterCheck::Hybrid; break;
    case AnalyticalMode::WoFine: c.fine = false; break;
    case AnalyticalMode::WoCoarseRatio: c.coarse = false, c.cluster_check.check = ClusterCheck::Ratio; break;
    case AnalyticalMode::WoCoarseMagnitude: c.coarse = false, c.cluster_check.check = ClusterCheck::Magnitude; break;
    case AnalyticalMode::WoCoarseHybrid: c.coarse = false, c.cluster_check.check = ClusterCheck::Hybrid; break;
    case AnalyticalMode::Improved: break;
  }
  if (mode != AnalyticalMode::Improved) {
    authors_parameters(c);
    return c;
  }
  c.cluster_check.check = ClusterCheck::Hybrid;
  c.shape_classifier = true;
  c.plane_to_densest_layer = true;
  c.ransac.iterations = 200;
  c.ransac.score_sample = 2000;
  // Every second row of the range image (see row_step): an OS1-128's image becomes a square
  // grid of 0.7 deg, and every stage does half the work. The values below were searched for it
  // (`trussseg tune`, docs in README "Analytical segmentation") on 40 ortho-test + 40
  // crossed-test scans of their own seed (77), never on the test sets, and rounded; then re-tuned
  // for the realistic OS1-128 (docs/results/mixed-pixels.md) on 30 + 30 realistic validation scans
  // (seeds 100-109, scans 20, 50, 80): normals_max_distance, rg_smoothness_deg,
  // rg_min_cluster_size, planarity_max, coplanar_tolerance, linear_max, density_radius and the
  // two realism stages below.
  c.row_step = 2;
  c.voxel_leaf = 0.15f;
  c.ransac.distance_threshold = 0.49f;
  // The whole 5 x 5 window of the square grid, 8 nearest of them: a bar face seen a few pixels
  // wide still gets a neighbourhood of its own.
  c.normals.k = 8;
  c.normals.window = 2;
  c.normals.window_candidates = 0;
  c.normals.max_distance = 1.2f;
  // Small regions and a loose angle let short bar stubs at nodes form regions of their own.
  c.region_growing.smoothness_deg = 17.5f;
  c.region_growing.curvature_threshold = 0.055f;
  c.region_growing.min_cluster_size = 5;
  c.bar_max_width = 0.455f;
  c.support_min_width = 0.45f;
  // Broad planar regions off the support plane that fill less than 95 % of their rectangle are
  // lattice faces (one fills about a quarter), not walls or plates.
  c.support_min_fill = 0.95f;
  // ... unless a fifth of its filled cells are interior (all eight neighbours filled): a plate whose
  // rectangle the bars' shadows or the view leave part empty. Chosen on the validation structure
  // family (docs/results/regression-baseline.md, issue #35): walkways and roofs are background.
  c.support_min_interior = 0.2f;
  c.planarity_max = 0.053f;
  c.coplanar_tolerance = 0.07f;
  c.linear_max = 0.07f;
  c.vote_rounds = 3;
  // A real sensor's scans (docs/results/sensor.md): returns blended between a bar's edge and what lies
  // behind it float in the air; dropped before every stage they neither join a bar's region nor
  // pull its neighbours' normals (seg/mixed_pixels.hpp). Points in no region within 3 cm of the
  // support plane are ground next to a bar's foot, whose neighbourhoods straddle both.
  c.mixed_pixel_filter = true;
  c.ground_snap = 0.03f;
  // Normals from ranges averaged over the 5 x 5 window's symmetric pairs that continue a smooth
  // surface (second difference within 2.5 cm): the range noise of close bar faces (1.5 cm against
  // a neighbourhood a few centimetres wide) no longer breaks them up (docs/results/mixed-pixels.md;
  // chosen on the realistic and clean validation scans 20, 50, 80 of seeds 100-109).
  c.range_smoothing.window = 2;
  c.range_smoothing.tolerance = 0.025f;
  // The regions and the clutter components already decide what is structure; the density
  // filter is left to drop isolated returns (no other structure point within 0.77 m).
  c.density_filter.radius = 0.77f;
  c.density_filter.min_neighbours = 1;
  return c;
}

void validate(const AnalyticalConfig& c) {
  auto fail = [](const std::string& key, const std::string& what) { throw InputError("key '" + key + "': " + what); };
  auto positive = [&](float v, const char* key) {
    if (!(v > 0) || !std::isfinite(v)) fail(key, "must be a positive number");
  };
  bool known = false;
  for (AnalyticalMode m : kModes) known = known || m == c.mode;
  if (!known) fail("mode", "unknown analytical mode " + std::to_string(int(c.mode)));
  if (c.row_step < 1 || c.row_step > 8) fail("row_step", "must be in [1, 8]");
  // Lengths that size hash-grid cells have a floor of 1 mm: below it every point of a scan falls
  // into one (clamped) cell and the method degenerates.
  auto length = [&](float v, const char* key, float hi) {
    if (!(v >= 1e-3f && v <= hi)) fail(key, "must be in [0.001, " + std::to_string(int(hi)) + "] m");
  };
  length(c.voxel_leaf, "voxel_leaf", 100.0f);
  positive(c.ransac.distance_threshold, "ransac_threshold");
  if (c.ransac.iterations < 1 || c.ransac.iterations > 10000000) fail("ransac_iterations", "must be in [1, 1e7]");
  if (c.ransac.score_sample < 0) fail("ransac_score_sample", "must be >= 0");
  if (c.normals.k < 3 || c.normals.k > 1024) fail("normals_k", "must be in [3, 1024]");
  if (c.normals.window < 1 || c.normals.window > 64) fail("normals_window", "must be in [1, 64]");
  if (c.normals.window_candidates < 0) fail("normals_window_candidates", "must be >= 0 (0 = whole window)");
  if (c.rg_k != 0 && (c.rg_k < 3 || c.rg_k > 1024)) fail("rg_k", "must be 0 (the normals' lists) or in [3, 1024]");
  positive(c.normals.max_distance, "normals_max_distance");
  if (!(c.region_growing.smoothness_deg >= 0 && c.region_growing.smoothness_deg <= 180)) fail("rg_smoothness_deg", "must be in [0, 180]");
  if (!(c.region_growing.curvature_threshold >= 0) || !std::isfinite(c.region_growing.curvature_threshold))
    fail("rg_curvature_threshold", "must be >= 0");
  if (c.region_growing.min_cluster_size < 1) fail("rg_min_cluster_size", "must be >= 1");
  if (c.region_growing.max_cluster_size < c.region_growing.min_cluster_size) fail("rg_max_cluster_size", "must be >= rg_min_cluster_size");
  const ClusterCheck check = c.cluster_check.check;
  if (check != ClusterCheck::Ratio && check != ClusterCheck::Magnitude && check != ClusterCheck::Hybrid)
    fail("cluster_check", "must be ratio, magnitude or hybrid, got " + std::to_string(int(check)));
  positive(c.cluster_check.max_ratio, "ratio_threshold");
  positive(c.cluster_check.max_extent, "magnitude_threshold");
  length(c.density_filter.radius, "density_radius", 1000.0f);
  if (c.density_filter.min_neighbours < 0 || c.density_filter.min_neighbours > 10000) fail("density_min_neighbours", "must be in [0, 10000]");
  if (!(c.density_filter.reference_range >= 0) || !std::isfinite(c.density_filter.reference_range))
    fail("density_reference_range", "must be >= 0");
  if (c.density_filter.min_floor < 0) fail("density_min_floor", "must be >= 0");
  positive(c.bar_max_width, "bar_max_width");
  positive(c.support_min_width, "support_min_width");
  positive(c.planarity_max, "planarity_max");
  if (!(c.support_min_fill >= 0 && c.support_min_fill <= 1)) fail("support_min_fill", "must be in [0, 1]");
  if (!(c.linear_max >= 0 && c.linear_max < 1)) fail("linear_max", "must be in [0, 1)");
  if (!(c.coplanar_tolerance >= 0) || !std::isfinite(c.coplanar_tolerance)) fail("coplanar_tolerance", "must be >= 0");
  if (c.vote_rounds < 0 || c.vote_rounds > 100) fail("vote_rounds", "must be in [0, 100]");
  auto cosine = [&](float v, const char* key) {
    if (!(v >= 0 && v <= 1)) fail(key, "must be in [0, 1] (a cosine)");
  };
  auto factor = [&](float v, const char* key) {
    if (!(v >= 0) || !std::isfinite(v)) fail(key, "must be >= 0");
  };
  cosine(c.line_min_rise, "line_min_rise");
  cosine(c.parallel_min_cos, "parallel_min_cos");
  cosine(c.vote_parallel_min_cos, "vote_parallel_min_cos");
  factor(c.ground_like_slab_factor, "ground_like_slab_factor");
  factor(c.vote_ground_factor, "vote_ground_factor");
  length(c.fill_cell, "fill_cell", 100.0f);
  if (!(c.support_min_interior >= 0 && c.support_min_interior <= 1)) fail("support_min_interior", "must be in [0, 1]");
  if (!(c.ground_snap >= 0) || !std::isfinite(c.ground_snap)) fail("ground_snap", "must be >= 0");
  positive(c.mixed_pixels.min_step, "mixed_min_step");
  if (!(c.mixed_pixels.range_step >= 0 && c.mixed_pixels.range_step <= 1)) fail("mixed_range_step", "must be in [0, 1]");
  if (!(c.mixed_pixels.flat_ratio >= 0 && c.mixed_pixels.flat_ratio <= 1)) fail("mixed_flat_ratio", "must be in [0, 1]");
  positive(c.mixed_pixels.max_gap, "mixed_max_gap");
  if (c.range_smoothing.window < 0 || c.range_smoothing.window > RangeSmoothingConfig::kMaxWindow)
    fail("smooth_window", "must be in [0, " + std::to_string(RangeSmoothingConfig::kMaxWindow) + "] (0 = off)");
  factor(c.range_smoothing.tolerance, "smooth_tolerance");
  factor(c.range_smoothing.range_tolerance, "smooth_range_tolerance");
}


// A reference to one (possibly nested) field: a captureless lambda, made a plain function pointer.
#define FIELD(member) +[](AnalyticalConfig& c) -> auto& { return c.member; }

// One row per YAML key, the flat names users' files have always used; the YAML parser and dump
// (config/analytical_config_yaml.cpp) and `tune` all come from here.
const std::vector<AnalyticalConfigField>& analytical_config_fields() {
  static const std::vector<AnalyticalConfigField> f = {
      {"coarse", FIELD(coarse), "run the coarse step (voxel grid + RANSAC support plane)"},
      {"fine", FIELD(fine), "run the fine step (region growing + region test)"},
      {"density", FIELD(density), "run the density filter on the structure points"},
      {"row_step", FIELD(row_step), "organized input: segment every row_step-th row, the rest from their nearest segmented pixel (1 = all)"},
      {"voxel_leaf", FIELD(voxel_leaf), "voxel side of the RANSAC input (m); paper modes 0.15"},
      {"ransac_threshold", FIELD(ransac.distance_threshold), "plane inlier distance = ground slab half-thickness (m); paper modes 0.8"},
      {"ransac_iterations", FIELD(ransac.iterations), "RANSAC hypotheses (fixed count)"},
      {"ransac_seed", FIELD(ransac.seed), "RANSAC sampler seed"},
      {"ransac_score_sample", FIELD(ransac.score_sample), "score hypotheses on at most this many voxels (0 = all)"},
      {"ransac_refine", FIELD(ransac.refine), "least-squares refit on the inliers"},
      {"plane_to_densest_layer", FIELD(plane_to_densest_layer), "improved: move the plane onto the densest layer of the slab"},
      {"normals_k", FIELD(normals.k), "neighbours (point included) for normals, and for region growing unless rg_k"},
      {"normals_window", FIELD(normals.window), "organized input: half-size of the neighbour window (pixels)"},
      {"normals_max_distance", FIELD(normals.max_distance), "organized input: farthest window neighbour (m)"},
      {"normals_window_candidates", FIELD(normals.window_candidates),
       "organized input: search only this many angularly nearest window pixels (0 = whole window)"},
      {"normals_whole_cloud", FIELD(normals_whole_cloud),
       "normals from neighbourhoods over every point, not only the fine step's domain (authors' code)"},
      {"rg_k", FIELD(rg_k), "region growing neighbours (point included) within the domain; 0 = the normals' lists"},
      {"rg_seed_normal", FIELD(region_growing.compare_with_seed),
       "region growing compares with the region's seed normal (PCL smooth mode off, authors' code)"},
      {"rg_smoothness_deg", FIELD(region_growing.smoothness_deg), "max angle between neighbouring normals in a region (deg)"},
      {"rg_curvature_threshold", FIELD(region_growing.curvature_threshold), "curvature above which a point does not propagate"},
      {"rg_min_cluster_size", FIELD(region_growing.min_cluster_size), "smaller regions are dropped (points)"},
      {"rg_max_cluster_size", FIELD(region_growing.max_cluster_size), "larger regions are dropped (points)"},
      {"cluster_check", FIELD(cluster_check.check), "region test: ratio | magnitude | hybrid"},
      {"ratio_threshold", FIELD(cluster_check.max_ratio), "accept a region if lambda1/lambda2 <= this; paper modes 0.3 (wocoarse 0.075)"},
      {"magnitude_threshold", FIELD(cluster_check.max_extent), "accept a region if its main-axis extent < this (m); paper modes 1.4 (wocoarse 2)"},
      {"density_radius", FIELD(density_filter.radius), "density filter radius (m); paper modes 0.25"},
      {"density_min_neighbours", FIELD(density_filter.min_neighbours), "other structure points (any, density_count_all) needed in the radius; paper modes 10"},
      {"density_reference_range", FIELD(density_filter.reference_range),
       "range-aware density: required count falls as (ref/range)^2 beyond this range (m); 0 = fixed"},
      {"density_min_floor", FIELD(density_filter.min_floor), "lowest required count far away (range-aware only)"},
      {"density_count_all", FIELD(density_filter.count_all),
       "density filter counts every point in the radius, not only structure points (authors' code)"},
      {"shape_classifier", FIELD(shape_classifier), "improved: classify regions by shape instead of the coarse slab"},
      {"bar_max_width", FIELD(bar_max_width), "improved: widest bar face (m)"},
      {"support_min_width", FIELD(support_min_width), "improved: narrowest support surface (m)"},
      {"support_min_fill", FIELD(support_min_fill), "improved: min filled fraction of a support surface's rectangle (0 = off)"},
      {"planarity_max", FIELD(planarity_max), "improved: max out-of-plane spread of a bar face (m)"},
      {"vote_rounds", FIELD(vote_rounds), "improved: label propagation rounds for points outside any region"},
      {"linear_max", FIELD(linear_max), "improved: neighbourhoods with lambda1/lambda2 below this give no normal"},
      {"component_filter", FIELD(component_filter), "improved: drop connected groups dominated by non-bar regions (trees)"},
      {"coplanar_tolerance", FIELD(coplanar_tolerance),
       "improved: regions parallel to and within this distance of the support plane are support (m)"},
      {"line_min_rise", FIELD(line_min_rise),
       "improved: a line-like point whose |cos| with the support normal is above this is a bar (0.5: rises > 30 deg)"},
      {"parallel_min_cos", FIELD(parallel_min_cos),
       "improved: a region is parallel to the support plane above this |cos| of the normals (0.906 = cos 25 deg)"},
      {"ground_like_slab_factor", FIELD(ground_like_slab_factor),
       "improved: parallel regions within this many ransac_threshold of the plane skip the support_min_fill test"},
      {"vote_parallel_min_cos", FIELD(vote_parallel_min_cos),
       "improved: vote: a point lies like the support above this |cos| of its normal with the plane's"},
      {"vote_ground_factor", FIELD(vote_ground_factor),
       "improved: vote: ... and within this many coplanar_tolerance of the plane (then the majority decides)"},
      {"fill_cell", FIELD(fill_cell), "improved: cell side of the support_min_fill grid (m)"},
      {"support_min_interior", FIELD(support_min_interior),
       "improved: ... or support when this fraction of its filled cells have all 8 neighbours filled (plates; 0 = off)"},
      {"ground_snap", FIELD(ground_snap), "improved: points in no region within this distance of the support plane are background (m; 0 = off)"},
      {"mixed_pixel_filter", FIELD(mixed_pixel_filter),
       "organized input: drop mixed pixels (between a bar's edge and the background) before every stage"},
      {"mixed_min_step", FIELD(mixed_pixels.min_step), "mixed pixels: both range steps around one exceed this (m) ..."},
      {"mixed_range_step", FIELD(mixed_pixels.range_step), "mixed pixels: ... plus this times its range (m per m)"},
      {"mixed_flat_ratio", FIELD(mixed_pixels.flat_ratio), "mixed pixels: a side is flat where the next step is below this fraction"},
      {"mixed_max_gap", FIELD(mixed_pixels.max_gap), "mixed pixels: the two neighbours lie at most this far apart in range (m)"},
      {"smooth_window", FIELD(range_smoothing.window),
       "organized input: normals from ranges smoothed along the beams over this half-window (pixels; 0 = off)"},
      {"smooth_tolerance", FIELD(range_smoothing.tolerance),
       "range smoothing: a symmetric pair joins the mean if |r(a) + r(b) - 2 r| is below this (m) ..."},
      {"smooth_range_tolerance", FIELD(range_smoothing.range_tolerance), "range smoothing: ... plus this times the range (m per m)"},
  };
  return f;
}
#undef FIELD

const AnalyticalConfigField* find_analytical_config_field(std::string_view key) {
  for (const auto& f : analytical_config_fields())
    if (key == f.key) return &f;
  return nullptr;
}

}  // namespace trussseg
