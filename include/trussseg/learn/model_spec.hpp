#pragma once
// The description of a segmentation network: its architecture and hyper-parameters, as model.json
// and run.json store them (to_json / model_spec_from_json). Needs no libtorch, so that the parser
// can be fuzzed alone (fuzz/fuzz_model.cpp); model.hpp builds networks from it.
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "trussseg/learn/features.hpp"

namespace trussseg::learn {

/// BatchNorm normalizes each channel over the rows of the whole batch, with running averages at
/// inference; ScanNorm normalizes each channel over the rows of each scan, the same in training
/// and at inference (no running statistics).
enum class Norm { batch, scan };

/// "batch" | "scan"; throws InputError naming `source` otherwise.
Norm parse_norm(const std::string& name, const std::string& source);
std::string to_string(Norm norm);

/// One set-abstraction level of PointNet++ (single-scale grouping).
struct SetAbstractionSpec {
  int npoint = 1024;        ///< centroids chosen by farthest point sampling
  float radius = 0.1f;      ///< ball radius (m)
  int nsample = 32;         ///< neighbours per ball
  std::vector<int> mlp;     ///< widths of the shared MLP
};

/// PointNet: per-point MLP before the local/global split, after it, and the segmentation head.
struct PointNetSpec {
  std::vector<int> local{64, 64};
  std::vector<int> global{64, 128, 1024};
  std::vector<int> head{256, 128};
  /// Normalization layers. BatchNorm ("batch", PointNet's original) suits batches of many small
  /// samples; a batch here is a few whole scans, and PointNet's max-pooled global features then
  /// depend on the statistics of the scans in the batch, which the statistics used at inference do
  /// not reproduce: its validation loss rose while its training loss fell. ScanNorm ("scan")
  /// normalizes over the points of each scan, in training as at inference. model.json written
  /// before this option has no key and means "batch".
  Norm norm = Norm::scan;
};

/// PointNet++ SSG: set abstraction levels and feature-propagation widths (fp[i] decodes level i+1
/// onto level i; fp[0] onto the input points), then a per-point head.
struct PointNet2Spec {
  std::vector<SetAbstractionSpec> sa;
  std::vector<std::vector<int>> fp;
  std::vector<int> head{128};
};

/// MinkUNet (minkunet.hpp); the defaults are MinkUNet34C.
struct MinkUNetSpec {
  float voxel = 0.05f;  ///< voxel side (m), paper §6.1.2
  int stem = 32;        ///< stem convolution's output channels (MinkowskiEngine's INIT_DIM)
  int stem_kernel = 5;
  std::vector<int> encoder_planes{32, 64, 128, 256};
  std::vector<int> encoder_blocks{2, 3, 4, 6};
  std::vector<int> decoder_planes{256, 128, 96, 96};
  std::vector<int> decoder_blocks{2, 2, 2, 2};
  /// Side (m) of the square columns (all heights, around a random valid point) that training
  /// feeds instead of whole scans, to fit a CPU's time; 0: whole scans. Inference always runs on
  /// whole scans: a convolution's output at a site depends on its neighbourhood only.
  float crop = 0;
};

/// Point Transformer V3 (ptv3.hpp); the defaults are the configuration of the authors' Pointcept
/// config for the paper (PT-v3m1): encoder stages 0..4, decoder stages 0..3 (decoder stage s
/// returns to encoder stage s).
struct PTv3Spec {
  float grid = 0.05f;  ///< grid-sampling cell side (m), paper §6.1.2
  int stem_kernel = 5;
  /// Serialization orders (ptv3/serialization.hpp names); block i of a stage attends along
  /// order i % orders. Shuffled per forward pass in training when shuffle_orders is set.
  std::vector<std::string> orders{"z", "z-trans", "hilbert", "hilbert-trans"};
  bool shuffle_orders = true;
  std::vector<int> enc_depths{2, 2, 2, 6, 2};
  std::vector<int> enc_channels{32, 64, 128, 256, 512};
  std::vector<int> enc_heads{2, 4, 8, 16, 32};
  std::vector<int> enc_patch{1024, 1024, 1024, 1024, 1024};
  std::vector<int> dec_depths{2, 2, 2, 2};
  std::vector<int> dec_channels{64, 64, 128, 256};
  std::vector<int> dec_heads{4, 4, 8, 16};
  std::vector<int> dec_patch{1024, 1024, 1024, 1024};
  double mlp_ratio = 4;
  double drop_path = 0.3;  ///< largest DropPath rate (linear from 0 over the blocks)
  std::string attention = "matmul";  ///< "matmul" | "sdpa" (ptv3/attention.hpp)
  /// Side (m) of the training crops (as MinkUNetSpec::crop); 0: whole scans.
  float crop = 0;
};

/// One struct per architecture: each carries its own hyper-parameters.
using Architecture = std::variant<PointNetSpec, PointNet2Spec, MinkUNetSpec, PTv3Spec>;

/// An architecture and what every architecture has. Defaults are documented in docs/learning.md.
struct ModelSpec {
  Architecture arch;
  FeatureSet features{true, false, true};
  /// Side (m) of the square blocks the network sees instead of whole scans, in training and at
  /// inference (blocks.hpp); 0: whole scans. The sample size (input.points) then counts points per
  /// block. In model.json as "block_m", absent for whole scans.
  float block = 0;
  /// "pointnet" | "pointnet2" | "minkunet34c" | "ptv3" (model.json's architecture.kind).
  std::string kind() const;
  /// Whether the network reads voxels (every point of its input, no fixed-size sample).
  bool voxel_input() const { return std::holds_alternative<MinkUNetSpec>(arch) || std::holds_alternative<PTv3Spec>(arch); }
  /// A voxel network's cell side (m); 0 for the others.
  float voxel() const;
  /// A voxel network's training crop side (m); 0 for whole scans and the other networks.
  float train_crop() const;
  void set_train_crop(float side);
};

/// PointNet++ default levels: the paper's radii 0.1/0.2/0.4/0.8 m scaled by `radius_scale` and
/// centroid counts for an input of `points` points (1/4, 1/16, 1/64, 1/256 of it).
ModelSpec default_pointnet2_spec(FeatureSet f, int points, float radius_scale);
ModelSpec default_pointnet_spec(FeatureSet f);
/// MinkUNet34C as MinkowskiEngine defines it.
ModelSpec default_minkunet_spec(FeatureSet f);
/// PTv3 in the paper's configuration, or (small) a CPU-sized one: the same layout with half
/// the channels, one block per stage and patches of 256 (docs/results/ptv3.md gives both costs).
ModelSpec default_ptv3_spec(FeatureSet f, bool small = false);

/// Throws InputError (prefixed by `source`) on an inconsistent PTv3 configuration.
void check_ptv3_spec(const PTv3Spec& spec, const std::string& source);

/// `j` as an int: an integer within int's range, else InputError "WHAT: expected an integer ..."
/// (nlohmann's get<int> casts 1e300, which is undefined, and wraps 2^32 + 64 to a width of 64).
int json_int(const nlohmann::json& j, const std::string& what);
/// A list of such integers.
std::vector<int> json_ints(const nlohmann::json& j, const std::string& what);

nlohmann::json to_json(const ModelSpec& spec);
/// Throws InputError naming `source` on a malformed description.
ModelSpec model_spec_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace trussseg::learn
