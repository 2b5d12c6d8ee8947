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
/// fixes where the config has none), checked decision by decision against it (docs/peer-rs-seg.md).
void authors_parameters(AnalyticalConfig& c) {
  c.voxel_leaf = 0.15f;        // VOXEL_SIZE
  c.ransac_threshold = 0.8f;   // SAC_THRESHOLD: RANSAC inliers and the ground slab
  c.ransac_iterations = 1000;
  c.normals_k = 30;            // REGROW.normals.knn, over the whole cloud
  c.normals_whole_cloud = true;
  c.rg_seed_normal = true;     // PCL smooth mode off
  c.rg_curvature_threshold = 1.0f;  // curvature_th: above any PCA curvature (<= 1/3), so no stop
  if (c.coarse) {
    c.rg_k = 20;               // REGROW.num_neighbors
    c.rg_smoothness_deg = 25;  // REGROW.smoothness
    c.rg_min_cluster_size = 15;
    c.ratio_threshold = 0.3f;  // RAT_TH
    c.magnitude_threshold = 1.4f;  // MAG_TH
  } else {
    // Without the coarse step the code grows regions over the whole cloud with fixed values and
    // derives the thresholds from the node size: ratio NODE_WIDTH / NODE_LENGTH = 0.15 / 2,
    // magnitude NODE_LENGTH = 2 m.
    c.rg_k = 10;
    c.rg_smoothness_deg = 10;
    c.rg_min_cluster_size = 50;
    c.rg_max_cluster_size = 25000;
    c.ratio_threshold = 0.075f;
    c.magnitude_threshold = 2.0f;
  }
  c.density_radius = 0.25f;    // DENSITY.radius
  c.density_min_neighbours = 10;  // DENSITY.threshold
  c.density_count_all = true;  // PCL RadiusOutlierRemoval searches the whole cloud
}

}  // namespace

std::vector<std::string> analytical_mode_names() {
  return {"ratio", "magnitude", "hybrid", "wofine", "wocoarse_ratio", "wocoarse_magnitude", "wocoarse_hybrid",
          "improved"};
}

AnalyticalConfig analytical_config_for_mode(std::string_view mode) {
  AnalyticalConfig c = paper_base();
  c.mode = std::string(mode);
  if (mode == "ratio" || mode == "magnitude" || mode == "hybrid") {
    c.cluster_check = std::string(mode);
    authors_parameters(c);
  } else if (mode == "wofine") {
    c.fine = false;
    authors_parameters(c);
  } else if (mode == "wocoarse_ratio" || mode == "wocoarse_magnitude" || mode == "wocoarse_hybrid") {
    c.coarse = false;
    c.cluster_check = std::string(mode.substr(std::string_view("wocoarse_").size()));
    authors_parameters(c);
  } else if (mode == "improved") {
    c.cluster_check = "hybrid";
    c.shape_classifier = true;
    c.plane_to_densest_layer = true;
    c.ransac_iterations = 200;
    c.ransac_score_sample = 2000;
    // Every second row of the range image (see row_step): an OS1-128's image becomes a square
    // grid of 0.7 deg, and every stage does half the work. The values below were searched for it
    // (`trussseg tune`, docs in README "Analytical segmentation") on 40 ortho-test + 40
    // crossed-test scans of their own seed (77), never on the test sets, and rounded; then re-tuned
    // for the realistic OS1-128 (docs/mixed-pixels.md) on 30 + 30 realistic validation scans
    // (seeds 100-109, scans 20, 50, 80): normals_max_distance, rg_smoothness_deg,
    // rg_min_cluster_size, planarity_max, coplanar_tolerance, linear_max, density_radius and the
    // two realism stages below.
    c.row_step = 2;
    c.voxel_leaf = 0.15f;
    c.ransac_threshold = 0.49f;
    // The whole 5 x 5 window of the square grid, 8 nearest of them: a bar face seen a few pixels
    // wide still gets a neighbourhood of its own.
    c.normals_k = 8;
    c.normals_window = 2;
    c.normals_window_candidates = 0;
    c.normals_max_distance = 1.2f;
    // Small regions and a loose angle let short bar stubs at nodes form regions of their own.
    c.rg_smoothness_deg = 17.5f;
    c.rg_curvature_threshold = 0.055f;
    c.rg_min_cluster_size = 5;
    c.bar_max_width = 0.455f;
    c.support_min_width = 0.45f;
    // Broad planar regions off the support plane that fill less than 95 % of their rectangle are
    // lattice faces (one fills about a quarter), not walls or plates.
    c.support_min_fill = 0.95f;
    c.planarity_max = 0.053f;
    c.coplanar_tolerance = 0.07f;
    c.linear_max = 0.07f;
    c.vote_rounds = 3;
    // A real sensor's scans (docs/sensor.md): returns blended between a bar's edge and what lies
    // behind it float in the air; dropped before every stage they neither join a bar's region nor
    // pull its neighbours' normals (seg/mixed_pixels.hpp). Points in no region within 3 cm of the
    // support plane are ground next to a bar's foot, whose neighbourhoods straddle both.
    c.mixed_pixel_filter = true;
    c.ground_snap = 0.03f;
    // The regions and the clutter components already decide what is structure; the density
    // filter is left to drop isolated returns (no other structure point within 0.77 m).
    c.density_radius = 0.77f;
    c.density_min_neighbours = 1;
  } else {
    std::string names;
    for (const auto& n : analytical_mode_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("mode: unknown analytical mode '" + std::string(mode) + "' (expected one of " + names + ")");
  }
  return c;
}

void validate(const AnalyticalConfig& c) {
  auto fail = [](const std::string& key, const std::string& what) { throw InputError("key '" + key + "': " + what); };
  auto positive = [&](float v, const char* key) {
    if (!(v > 0) || !std::isfinite(v)) fail(key, "must be a positive number");
  };
  bool known = false;
  for (const auto& n : analytical_mode_names()) known = known || n == c.mode;
  if (!known) fail("mode", "unknown analytical mode '" + c.mode + "'");
  if (c.row_step < 1 || c.row_step > 8) fail("row_step", "must be in [1, 8]");
  // Lengths that size hash-grid cells have a floor of 1 mm: below it every point of a scan falls
  // into one (clamped) cell and the method degenerates.
  auto length = [&](float v, const char* key, float hi) {
    if (!(v >= 1e-3f && v <= hi)) fail(key, "must be in [0.001, " + std::to_string(int(hi)) + "] m");
  };
  length(c.voxel_leaf, "voxel_leaf", 100.0f);
  positive(c.ransac_threshold, "ransac_threshold");
  if (c.ransac_iterations < 1 || c.ransac_iterations > 10000000) fail("ransac_iterations", "must be in [1, 1e7]");
  if (c.ransac_score_sample < 0) fail("ransac_score_sample", "must be >= 0");
  if (c.normals_k < 3 || c.normals_k > 1024) fail("normals_k", "must be in [3, 1024]");
  if (c.normals_window < 1 || c.normals_window > 64) fail("normals_window", "must be in [1, 64]");
  if (c.normals_window_candidates < 0) fail("normals_window_candidates", "must be >= 0 (0 = whole window)");
  if (c.rg_k != 0 && (c.rg_k < 3 || c.rg_k > 1024)) fail("rg_k", "must be 0 (the normals' lists) or in [3, 1024]");
  positive(c.normals_max_distance, "normals_max_distance");
  if (!(c.rg_smoothness_deg >= 0 && c.rg_smoothness_deg <= 180)) fail("rg_smoothness_deg", "must be in [0, 180]");
  if (!(c.rg_curvature_threshold >= 0) || !std::isfinite(c.rg_curvature_threshold))
    fail("rg_curvature_threshold", "must be >= 0");
  if (c.rg_min_cluster_size < 1) fail("rg_min_cluster_size", "must be >= 1");
  if (c.rg_max_cluster_size < c.rg_min_cluster_size) fail("rg_max_cluster_size", "must be >= rg_min_cluster_size");
  if (c.cluster_check != "ratio" && c.cluster_check != "magnitude" && c.cluster_check != "hybrid")
    fail("cluster_check", "must be ratio, magnitude or hybrid, got '" + c.cluster_check + "'");
  positive(c.ratio_threshold, "ratio_threshold");
  positive(c.magnitude_threshold, "magnitude_threshold");
  length(c.density_radius, "density_radius", 1000.0f);
  if (c.density_min_neighbours < 0 || c.density_min_neighbours > 10000) fail("density_min_neighbours", "must be in [0, 10000]");
  if (!(c.density_reference_range >= 0) || !std::isfinite(c.density_reference_range))
    fail("density_reference_range", "must be >= 0");
  if (c.density_min_floor < 0) fail("density_min_floor", "must be >= 0");
  positive(c.bar_max_width, "bar_max_width");
  positive(c.support_min_width, "support_min_width");
  positive(c.planarity_max, "planarity_max");
  if (!(c.support_min_fill >= 0 && c.support_min_fill <= 1)) fail("support_min_fill", "must be in [0, 1]");
  if (!(c.linear_max >= 0 && c.linear_max < 1)) fail("linear_max", "must be in [0, 1)");
  if (!(c.coplanar_tolerance >= 0) || !std::isfinite(c.coplanar_tolerance)) fail("coplanar_tolerance", "must be >= 0");
  if (c.vote_rounds < 0 || c.vote_rounds > 100) fail("vote_rounds", "must be in [0, 100]");
  if (!(c.ground_snap >= 0) || !std::isfinite(c.ground_snap)) fail("ground_snap", "must be >= 0");
  positive(c.mixed_min_step, "mixed_min_step");
  if (!(c.mixed_range_step >= 0 && c.mixed_range_step <= 1)) fail("mixed_range_step", "must be in [0, 1]");
  if (!(c.mixed_flat_ratio >= 0 && c.mixed_flat_ratio <= 1)) fail("mixed_flat_ratio", "must be in [0, 1]");
  positive(c.mixed_max_gap, "mixed_max_gap");
}

}  // namespace trussseg
