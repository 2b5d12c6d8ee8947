#pragma once
// A model directory: model.pt (weights), model.json (architecture, hyper-parameters, features,
// thresholds, training data, epochs, validation metrics) and MODEL_CARD.md for people.
#include <optional>
#include <torch/types.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trussseg/learn/model.hpp"
#include "trussseg/learn/precision.hpp"
#include "trussseg/learn/trainer.hpp"
#include "trussseg/seg/normals.hpp"

namespace trussseg::learn {

/// Bounds of the passes and samples per scan, given as options or read from model.json: a million
/// passes ran for minutes on one scan. 2^20 samples is the sparse networks' "every point".
inline constexpr int kMaxVotes = 1000;
inline constexpr int kMaxPoints = 1 << 20;

struct LoadedModel {
  ModelSpec spec;
  int points = 8192;
  NormalsConfig normals;
  double threshold_pr = 0.5, threshold_roc = 0.5;
  int votes = 1;  ///< inference.votes: passes predict_scan averages by default (thresholds were chosen so)
  Precision precision = Precision::fp32;  ///< the products' precision: inference.precision unless load_model_dir was given one
  nlohmann::json meta;  ///< the whole model.json
  std::shared_ptr<SegmentationNet> net;  ///< in eval mode, on `device`
  torch::Device device{torch::kCPU};
};

/// The first line of a libtorch error, without its backtrace: for one-line InputError messages.
std::string first_line(const c10::Error& e);

/// make_model(spec), with libtorch's refusals (out of memory) as InputError naming `source`.
std::shared_ptr<SegmentationNet> make_model_checked(const ModelSpec& spec, const std::string& source);

/// How model.pt stores its floating-point tensors. bf16 halves the file (MinkUNet34C's 37.8 M
/// weights: 151 MB in fp32); a network always computes with fp32 master weights, so bf16 weights are
/// widened again when they load.
enum class WeightStorage { fp32, bf16 };
/// "fp32" | "bf16"; anything else throws InputError naming --weights.
WeightStorage parse_weight_storage(const std::string& name);
std::string to_string(WeightStorage storage);

/// Saves a module's parameters and buffers atomically (temporary file + rename), as Module::save
/// lays them out, its floating-point tensors in `storage` (the module itself is not changed).
void save_weights(torch::nn::Module& module, const std::filesystem::path& path,
                  WeightStorage storage = WeightStorage::fp32);
/// Throws InputError naming the file if it is missing or does not match the module. Weights stored
/// in bf16 load as fp32.
void load_weights(torch::nn::Module& module, const std::filesystem::path& path, const torch::Device& device);

/// The normals settings a model was trained with, as model.json's input.normals holds them (the
/// fields that change a scan's features). normals_from_json throws nlohmann::json's exceptions.
nlohmann::json normals_to_json(const NormalsConfig& normals);
NormalsConfig normals_from_json(const nlohmann::json& j);

/// model.json + MODEL_CARD.md; model.pt is already there (train_model wrote it).
void write_model_dir(const std::filesystem::path& dir, const nlohmann::json& meta);
/// The description written by write_model_dir for a finished training.
nlohmann::json describe_model(const ModelSpec& spec, const TrainOptions& options, const NormalsConfig& normals,
                              const TrainSummary& summary, const nlohmann::json& data);

/// Throws InputError naming the directory or file on anything missing or malformed.
/// `points` > 0 encodes that many samples per scan instead of the trained count (input.points):
/// PointNet++'s set-abstraction centroid counts scale by the same factor, so each level keeps its
/// share of the sample and its balls their metric radius; PointNet is unchanged apart from the
/// sample. The weights do not depend on either count. Denser samples resolve thin structure
/// better at a cost in latency (docs/learning.md), but the stored thresholds were chosen at the
/// trained count.
/// `precision` is the products' precision (default: the model's own, inference.precision); with
/// bf16 on the CPU the sparse convolutions' weights are held in bf16 (sparse::Bf16WeightsScope).
LoadedModel load_model_dir(const std::filesystem::path& dir, const torch::Device& device, int points = 0,
                           std::optional<Precision> precision = std::nullopt);

/// The same network encoding `points` samples per scan: the spec with PointNet++'s centroid counts
/// scaled by points / trained_points (rounded, at least 1). PointNet specs are returned unchanged.
ModelSpec resample_spec(const ModelSpec& spec, int trained_points, int points);

/// Structure score in [0, 1] for every point of the scan (0 for invalid points): the encoder sees a
/// seeded sample of `points` valid points, every valid point is a query point. Block models
/// (spec.block > 0) do this per block of tile_blocks(), with `points` samples of each block scoring
/// its core points.
///
/// `votes` > 1 averages that many passes (test-time augmentation): pass v turns the input by
/// 2 pi v / votes about the vertical, draws its own samples and, for block models, shifts the tiling
/// by a quarter block in x, y or both, so a point near a core's edge also gets the context of a
/// block around it. votes = 1 is the plain single pass.
std::vector<float> predict_scan(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                                const torch::Device& device, std::uint64_t seed = 0, int votes = 1);

}  // namespace trussseg::learn
