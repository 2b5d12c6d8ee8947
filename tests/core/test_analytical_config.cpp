#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "trussseg/core/error.hpp"
#include "trussseg/config/analytical_config_yaml.hpp"

using namespace trussseg;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    parse_analytical_config(yaml, "cfg.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(AnalyticalConfig, PresetsMatchTheAuthorsImplementation) {
  auto names = analytical_mode_names();
  ASSERT_EQ(names.size(), 8u);
  for (const auto& m : names) EXPECT_NO_THROW(validate(analytical_config_for_mode(m))) << m;
  auto h = analytical_config_for_mode("hybrid");
  EXPECT_TRUE(h.coarse && h.fine && h.density);
  EXPECT_EQ(h.cluster_check.check, ClusterCheck::Hybrid);
  // config/config.yaml of github.com/Urwik/rs_seg_methods (analytical_rs_seg) and the values its
  // code fixes (docs/results/peer-rs-seg.md).
  EXPECT_FLOAT_EQ(h.voxel_leaf, 0.15f);
  EXPECT_FLOAT_EQ(h.ransac.distance_threshold, 0.8f);
  EXPECT_EQ(h.normals.k, 30);
  EXPECT_TRUE(h.normals_whole_cloud);
  EXPECT_EQ(h.rg_k, 20);
  EXPECT_TRUE(h.region_growing.compare_with_seed);
  EXPECT_FLOAT_EQ(h.region_growing.smoothness_deg, 25.0f);
  EXPECT_EQ(h.region_growing.min_cluster_size, 15);
  EXPECT_FLOAT_EQ(h.cluster_check.max_ratio, 0.3f);
  EXPECT_FLOAT_EQ(h.cluster_check.max_extent, 1.4f);
  EXPECT_FLOAT_EQ(h.density_filter.radius, 0.25f);
  EXPECT_EQ(h.density_filter.min_neighbours, 10);
  EXPECT_TRUE(h.density_filter.count_all);
  EXPECT_FALSE(h.shape_classifier);
  EXPECT_FALSE(analytical_config_for_mode("wofine").fine);
  auto w = analytical_config_for_mode("wocoarse_magnitude");
  EXPECT_FALSE(w.coarse);
  EXPECT_EQ(w.cluster_check.check, ClusterCheck::Magnitude);
  EXPECT_EQ(w.rg_k, 10);
  EXPECT_FLOAT_EQ(w.region_growing.smoothness_deg, 10.0f);
  EXPECT_EQ(w.region_growing.min_cluster_size, 50);
  EXPECT_EQ(w.region_growing.max_cluster_size, 25000);
  EXPECT_FLOAT_EQ(w.cluster_check.max_ratio, 0.15f / 2.0f);  // NODE_WIDTH / NODE_LENGTH
  EXPECT_FLOAT_EQ(w.cluster_check.max_extent, 2.0f);      // NODE_LENGTH
  // The improved mode keeps its own values.
  const auto imp = analytical_config_for_mode("improved");
  EXPECT_FALSE(imp.normals_whole_cloud || imp.region_growing.compare_with_seed || imp.density_filter.count_all);
  EXPECT_EQ(imp.rg_k, 0);
  EXPECT_EQ(AnalyticalConfig{}.mode, AnalyticalMode::Improved);
  EXPECT_EQ(analytical_config_for_mode("wocoarse_ratio").mode, AnalyticalMode::WoCoarseRatio);
  for (const auto& m : names) EXPECT_EQ(to_string(parse_analytical_mode(m)), m);
  EXPECT_THROW(analytical_config_for_mode("fancy"), InputError);
}

TEST(AnalyticalConfig, YamlRoundTripAndOverrides) {
  for (const auto& m : analytical_mode_names()) {
    AnalyticalConfig c = analytical_config_for_mode(m);
    c.density_filter.radius = 0.3f;
    c.ransac.seed = 123456789012345ull;
    EXPECT_EQ(parse_analytical_config(to_yaml(c), "rt"), c) << m;
  }
  AnalyticalConfig c = parse_analytical_config("mode: ratio\nratio_threshold: 0.2\ndensity: false\n", "x");
  EXPECT_EQ(c.mode, AnalyticalMode::Ratio);
  EXPECT_FLOAT_EQ(c.cluster_check.max_ratio, 0.2f);
  EXPECT_FALSE(c.density);
  EXPECT_EQ(parse_analytical_config("", "empty"), analytical_config_for_mode("improved"));
}

TEST(AnalyticalConfig, ModeArgumentReplacesTheFilesMode) {
  // the CLI's --mode with --config: that preset is the base, the file's other keys override it
  AnalyticalConfig want = analytical_config_for_mode("wofine");
  want.density_filter.radius = 0.3f;
  EXPECT_EQ(parse_analytical_config("mode: hybrid\ndensity_radius: 0.3\n", "x", "wofine"), want);
  EXPECT_EQ(parse_analytical_config("density_radius: 0.3\n", "x", "wofine"), want);
  EXPECT_EQ(parse_analytical_config("", "empty", "ratio"), analytical_config_for_mode("ratio"));
  EXPECT_EQ(parse_analytical_config("mode: hybrid\n", "x", ""), analytical_config_for_mode("hybrid"));
  EXPECT_THROW(parse_analytical_config("density_radius: 0.3\n", "x", "fancy"), InputError);
}

TEST(AnalyticalConfig, InvalidConfigsNameFileAndKey) {
  EXPECT_NE(error_of("mode: fancy\n").find("cfg.yaml"), std::string::npos);
  EXPECT_NE(error_of("mode: fancy\n").find("fancy"), std::string::npos);
  EXPECT_NE(error_of("voxel_size: 0.1\n").find("voxel_size"), std::string::npos);
  EXPECT_NE(error_of("density_radius: -0.25\n").find("density_radius"), std::string::npos);
  EXPECT_NE(error_of("ratio_threshold: 0\n").find("ratio_threshold"), std::string::npos);
  EXPECT_NE(error_of("normals_k: ten\n").find("normals_k"), std::string::npos);
  EXPECT_EQ(error_of("cluster_check: both\n"), "cfg.yaml: key 'cluster_check': must be ratio, magnitude or hybrid, got 'both'");
  EXPECT_EQ(parse_analytical_config("cluster_check: ratio\n", "x").cluster_check.check, ClusterCheck::Ratio);
  EXPECT_NE(error_of("[1, 2]\n").find("cfg.yaml"), std::string::npos);
  EXPECT_NE(error_of("a: [\n").find("cfg.yaml"), std::string::npos);
  EXPECT_NE(error_of("ransac_threshold: .nan\n").find("ransac_threshold"), std::string::npos);
  EXPECT_NE(error_of("row_step: 0\n").find("row_step"), std::string::npos);
  AnalyticalConfig bad;
  bad.normals.max_distance = -1;
  EXPECT_THROW(validate(bad), InputError);
  EXPECT_THROW(load_analytical_config("/nonexistent/x.yaml"), InputError);
}

TEST(AnalyticalConfig, ImprovedModeConstantsAreKeys) {
  // The numbers analytical.cpp had fixed, as defaults: cos 25 deg, 30 deg of rise, 0.9, 2 x, 0.3 m.
  const AnalyticalConfig d;
  EXPECT_FLOAT_EQ(d.parallel_min_cos, 0.906f);
  EXPECT_NEAR(d.parallel_min_cos, std::cos(25.0 * M_PI / 180), 1e-3);
  EXPECT_FLOAT_EQ(d.line_min_rise, 0.5f);
  EXPECT_NEAR(d.line_min_rise, std::sin(30.0 * M_PI / 180), 1e-6);
  EXPECT_FLOAT_EQ(d.vote_parallel_min_cos, 0.9f);
  EXPECT_FLOAT_EQ(d.ground_like_slab_factor, 2.0f);
  EXPECT_FLOAT_EQ(d.vote_ground_factor, 2.0f);
  EXPECT_FLOAT_EQ(d.fill_cell, 0.3f);
  const AnalyticalConfig c = parse_analytical_config(
      "parallel_min_cos: 0.8\nline_min_rise: 0.7\nvote_parallel_min_cos: 0.85\nground_like_slab_factor: 3\n"
      "vote_ground_factor: 1.5\nfill_cell: 0.2\n",
      "x");
  EXPECT_FLOAT_EQ(c.parallel_min_cos, 0.8f);
  EXPECT_FLOAT_EQ(c.line_min_rise, 0.7f);
  EXPECT_FLOAT_EQ(c.vote_parallel_min_cos, 0.85f);
  EXPECT_FLOAT_EQ(c.ground_like_slab_factor, 3.0f);
  EXPECT_FLOAT_EQ(c.vote_ground_factor, 1.5f);
  EXPECT_FLOAT_EQ(c.fill_cell, 0.2f);
  for (const char* bad : {"parallel_min_cos: 1.5\n", "line_min_rise: -0.1\n", "vote_parallel_min_cos: 2\n",
                          "ground_like_slab_factor: -1\n", "vote_ground_factor: -2\n", "fill_cell: 0\n"}) {
    const std::string key = std::string(bad).substr(0, std::string(bad).find(':'));
    EXPECT_NE(error_of(bad).find("key '" + key + "'"), std::string::npos) << bad << ": " << error_of(bad);
  }
}

TEST(AnalyticalConfig, CommittedPresetFilesMatchThePresets) {
  const std::filesystem::path dir = std::filesystem::path(TRUSSSEG_SOURCE_DIR) / "configs" / "analytical";
  for (const auto& m : analytical_mode_names()) {
    const auto file = dir / (m + ".yaml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    EXPECT_EQ(load_analytical_config(file), analytical_config_for_mode(m)) << m;
  }
  EXPECT_EQ(load_analytical_config(dir / "default.yaml"), analytical_config_for_mode("improved"));
  // The every-row variant of improved: a config file over the preset, loadable as it is.
  const AnalyticalConfig every_row = load_analytical_config(dir / "improved-every-row.yaml");
  EXPECT_EQ(every_row.mode, AnalyticalMode::Improved);
  EXPECT_EQ(every_row.row_step, 1);
  EXPECT_EQ(analytical_config_for_mode("improved").row_step, 2);
}
