#include "trussseg/learn/model_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/ptv3/serialization.hpp"

namespace trussseg::learn {

Norm parse_norm(const std::string& name, const std::string& source) {
  if (name == "batch") return Norm::batch;
  if (name == "scan") return Norm::scan;
  throw InputError(source + ": normalization '" + name + "' is not batch or scan");
}

std::string to_string(Norm norm) { return norm == Norm::batch ? "batch" : "scan"; }

ModelSpec default_pointnet_spec(FeatureSet f) {
  ModelSpec s;
  s.arch = PointNetSpec{};
  s.features = f;
  return s;
}

ModelSpec default_pointnet2_spec(FeatureSet f, int points, float radius_scale) {
  ModelSpec s;
  s.features = f;
  PointNet2Spec a;
  const float radii[4] = {0.1f, 0.2f, 0.4f, 0.8f};
  const std::vector<int> mlps[4] = {{32, 32, 64}, {64, 64, 128}, {128, 128, 256}, {256, 256, 512}};
  int n = points;
  for (int l = 0; l < 4; ++l) {
    n = std::max(1, n / 4);
    a.sa.push_back({n, radii[l] * radius_scale, 32, mlps[l]});
  }
  a.fp = {{128, 128, 128}, {256, 128}, {256, 256}, {256, 256}};
  s.arch = a;
  return s;
}

ModelSpec default_minkunet_spec(FeatureSet f) {
  ModelSpec s;
  s.arch = MinkUNetSpec{};
  s.features = f;
  return s;
}

ModelSpec default_ptv3_spec(FeatureSet f, bool small) {
  ModelSpec s;
  PTv3Spec a;
  if (small) {
    a.enc_depths = {1, 1, 1, 1, 1};
    a.enc_channels = {16, 32, 64, 128, 256};
    a.enc_heads = {1, 2, 4, 8, 16};
    a.enc_patch = {256, 256, 256, 256, 256};
    a.dec_depths = {1, 1, 1, 1};
    a.dec_channels = {32, 32, 64, 128};
    a.dec_heads = {2, 2, 4, 8};
    a.dec_patch = {256, 256, 256, 256};
  }
  s.arch = a;
  s.features = f;
  return s;
}

float ModelSpec::voxel() const {
  if (const auto* m = std::get_if<MinkUNetSpec>(&arch)) return m->voxel;
  if (const auto* t = std::get_if<PTv3Spec>(&arch)) return t->grid;
  return 0;
}

float ModelSpec::train_crop() const {
  if (const auto* m = std::get_if<MinkUNetSpec>(&arch)) return m->crop;
  if (const auto* t = std::get_if<PTv3Spec>(&arch)) return t->crop;
  return 0;
}

void ModelSpec::set_train_crop(float side) {
  if (auto* m = std::get_if<MinkUNetSpec>(&arch)) m->crop = side;
  if (auto* t = std::get_if<PTv3Spec>(&arch)) t->crop = side;
}

std::string ModelSpec::kind() const {
  struct Name {
    const char* operator()(const PointNetSpec&) const { return "pointnet"; }
    const char* operator()(const PointNet2Spec&) const { return "pointnet2"; }
    const char* operator()(const MinkUNetSpec&) const { return "minkunet34c"; }
    const char* operator()(const PTv3Spec&) const { return "ptv3"; }
  };
  return std::visit(Name{}, arch);
}

namespace {

struct ToJson {
  nlohmann::json& j;
  void operator()(const PointNetSpec& a) const {
    j["local_mlp"] = a.local;
    j["global_mlp"] = a.global;
    j["head_mlp"] = a.head;
    j["norm"] = to_string(a.norm);
  }
  void operator()(const PointNet2Spec& a) const {
    nlohmann::json sa = nlohmann::json::array();
    for (const auto& l : a.sa)
      sa.push_back({{"npoint", l.npoint}, {"radius", l.radius}, {"nsample", l.nsample}, {"mlp", l.mlp}});
    j["set_abstraction"] = sa;
    j["feature_propagation"] = a.fp;
    j["head_mlp"] = a.head;
  }
  void operator()(const MinkUNetSpec& a) const {
    j["voxel_m"] = a.voxel;
    j["stem"] = a.stem;
    j["stem_kernel"] = a.stem_kernel;
    j["encoder_planes"] = a.encoder_planes;
    j["encoder_blocks"] = a.encoder_blocks;
    j["decoder_planes"] = a.decoder_planes;
    j["decoder_blocks"] = a.decoder_blocks;
    if (a.crop > 0) j["train_crop_m"] = a.crop;
  }
  void operator()(const PTv3Spec& a) const {
    j["grid_m"] = a.grid;
    j["stem_kernel"] = a.stem_kernel;
    j["orders"] = a.orders;
    j["shuffle_orders"] = a.shuffle_orders;
    j["enc_depths"] = a.enc_depths;
    j["enc_channels"] = a.enc_channels;
    j["enc_heads"] = a.enc_heads;
    j["enc_patch"] = a.enc_patch;
    j["dec_depths"] = a.dec_depths;
    j["dec_channels"] = a.dec_channels;
    j["dec_heads"] = a.dec_heads;
    j["dec_patch"] = a.dec_patch;
    j["mlp_ratio"] = a.mlp_ratio;
    j["drop_path"] = a.drop_path;
    j["attention"] = a.attention;
    if (a.crop > 0) j["train_crop_m"] = a.crop;
  }
};

// Bounds of what a model.json may ask for: a width of 2e9 made libtorch allocate terabytes and
// fail with a stack trace. The shipped models use widths up to 1024 and a few million weights.
constexpr int kMaxWidth = 16384;
constexpr std::size_t kMaxListLength = 64;
constexpr double kMaxWeights = double(1 << 28);  // 1 GiB of float32

bool positive(const std::vector<int>& v) {
  return v.size() <= kMaxListLength && std::all_of(v.begin(), v.end(), [](int w) { return w > 0 && w <= kMaxWidth; });
}

/// The weights of consecutive layers of these widths (a lower bound of the network's size).
double chain_weights(const std::vector<int>& v) {
  double n = 0;
  for (std::size_t i = 1; i < v.size(); ++i) n += double(v[i - 1]) * double(v[i]);
  return n;
}

void check_weights(double weights, const std::string& source) {
  if (weights > kMaxWeights)
    throw InputError(source + ": the layers would hold more than 2^28 weights (" + std::to_string(std::llround(weights)) +
                     "); not a model this program wrote");
}

bool bounded(int v, int max) { return v > 0 && v <= max; }

bool finite_non_negative(float v) { return v >= 0 && std::isfinite(v); }

}  // namespace

void check_ptv3_spec(const PTv3Spec& a, const std::string& source) {
  const std::size_t n = a.enc_depths.size();
  if (n < 1 || a.enc_channels.size() != n || a.enc_heads.size() != n || a.enc_patch.size() != n)
    throw InputError(source + ": ptv3 needs one depth, channel, head and patch entry per encoder stage");
  if (a.dec_depths.size() != n - 1 || a.dec_channels.size() != n - 1 || a.dec_heads.size() != n - 1 || a.dec_patch.size() != n - 1)
    throw InputError(source + ": ptv3 needs one decoder stage fewer than encoder stages");
  if (!positive(a.enc_depths) || !positive(a.enc_channels) || !positive(a.enc_heads) || !positive(a.enc_patch) ||
      !positive(a.dec_depths) || !positive(a.dec_channels) || !positive(a.dec_heads) || !positive(a.dec_patch) ||
      !bounded(a.stem_kernel, 9))
    throw InputError(source + ": ptv3 depths, widths, heads and patch sizes must be in [1, 16384], the stem kernel in [1, 9]");
  check_weights(chain_weights(a.enc_channels) + chain_weights(a.dec_channels), source);
  for (std::size_t s = 0; s < n; ++s)
    if (a.enc_channels[s] % a.enc_heads[s] != 0 || (s + 1 < n && a.dec_channels[s] % a.dec_heads[s] != 0))
      throw InputError(source + ": ptv3 channels must be multiples of the heads of their stage");
  if (!(a.grid > 0) || !std::isfinite(a.grid)) throw InputError(source + ": grid_m must be a positive length");
  if (!finite_non_negative(a.crop)) throw InputError(source + ": train_crop_m must be a non-negative length");
  if (!(a.mlp_ratio > 0) || !(a.drop_path >= 0 && a.drop_path < 1)) throw InputError(source + ": mlp_ratio must be positive, drop_path in [0, 1)");
  if (a.attention != "matmul" && a.attention != "sdpa") throw InputError(source + ": attention must be matmul or sdpa");
  if (a.orders.empty()) throw InputError(source + ": ptv3 needs at least one serialization order");
  for (const auto& o : a.orders) ptv3::parse_serial_order(o);
}

nlohmann::json to_json(const ModelSpec& s) {
  nlohmann::json j{{"kind", s.kind()}, {"features", to_string(s.features)}};
  std::visit(ToJson{j}, s.arch);
  if (s.block > 0) j["block_m"] = s.block;
  return j;
}

int json_int(const nlohmann::json& j, const std::string& what) {
  if (j.is_number_unsigned()) {
    if (const auto u = j.get<std::uint64_t>(); u <= std::uint64_t(std::numeric_limits<int>::max())) return int(u);
  } else if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if (v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max()) return int(v);
  }
  throw InputError(what + ": expected an integer in [-2^31, 2^31), got " + (j.is_number() ? j.dump() : j.type_name()));
}

std::vector<int> json_ints(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw InputError(what + ": expected a list of integers, got " + std::string(j.type_name()));
  std::vector<int> v;
  for (const auto& x : j) v.push_back(json_int(x, what));
  return v;
}

ModelSpec model_spec_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    ModelSpec s;
    const std::string kind = j.at("kind").get<std::string>();
    s.features = parse_feature_set(j.at("features").get<std::string>());
    bool ok = true;
    if (kind == "pointnet") {
      PointNetSpec a;
      a.local = json_ints(j.at("local_mlp"), "local_mlp");
      a.global = json_ints(j.at("global_mlp"), "global_mlp");
      a.head = json_ints(j.at("head_mlp"), "head_mlp");
      a.norm = parse_norm(j.value("norm", std::string("batch")), source);
      ok = positive(a.local) && positive(a.global) && positive(a.head);
      if (ok) check_weights(chain_weights(a.local) + chain_weights(a.global) + chain_weights(a.head), source);
      s.arch = a;
    } else if (kind == "pointnet2") {
      PointNet2Spec a;
      for (const auto& l : j.at("set_abstraction"))
        a.sa.push_back({json_int(l.at("npoint"), "npoint"), l.at("radius").get<float>(), json_int(l.at("nsample"), "nsample"),
                        json_ints(l.at("mlp"), "mlp")});
      for (const auto& l : j.at("feature_propagation")) a.fp.push_back(json_ints(l, "feature_propagation"));
      a.head = json_ints(j.at("head_mlp"), "head_mlp");
      ok = positive(a.head) && a.sa.size() <= kMaxListLength && a.fp.size() <= kMaxListLength;
      double weights = chain_weights(a.head);
      for (const auto& l : a.sa) {
        ok = ok && positive(l.mlp) && bounded(l.npoint, 1 << 20) && bounded(l.nsample, 4096);
        weights += chain_weights(l.mlp);
      }
      for (const auto& l : a.fp) {
        ok = ok && positive(l);
        weights += chain_weights(l);
      }
      if (ok) check_weights(weights, source);
      s.arch = a;
    } else if (kind == "minkunet34c") {
      MinkUNetSpec a;
      a.voxel = j.at("voxel_m").get<float>();
      a.stem = json_int(j.at("stem"), "stem");
      a.stem_kernel = json_int(j.at("stem_kernel"), "stem_kernel");
      a.encoder_planes = json_ints(j.at("encoder_planes"), "encoder_planes");
      a.encoder_blocks = json_ints(j.at("encoder_blocks"), "encoder_blocks");
      a.decoder_planes = json_ints(j.at("decoder_planes"), "decoder_planes");
      a.decoder_blocks = json_ints(j.at("decoder_blocks"), "decoder_blocks");
      a.crop = j.value("train_crop_m", 0.f);
      if (!(a.voxel > 0) || !std::isfinite(a.voxel)) throw InputError(source + ": voxel_m must be a positive length");
      if (!finite_non_negative(a.crop)) throw InputError(source + ": train_crop_m must be a non-negative length");
      const std::size_t n = a.encoder_planes.size();
      if (n == 0 || a.encoder_blocks.size() != n || a.decoder_planes.size() != n || a.decoder_blocks.size() != n)
        throw InputError(source + ": encoder and decoder need as many plane as block entries, the same number each");
      ok = bounded(a.stem, kMaxWidth) && bounded(a.stem_kernel, 9) && positive(a.encoder_planes) &&
           positive(a.decoder_planes) && positive(a.encoder_blocks) && positive(a.decoder_blocks);
      if (ok) check_weights(27 * (chain_weights(a.encoder_planes) + chain_weights(a.decoder_planes)), source);
      s.arch = a;
    } else if (kind == "ptv3") {
      PTv3Spec a;
      a.grid = j.at("grid_m").get<float>();
      a.stem_kernel = json_int(j.at("stem_kernel"), "stem_kernel");
      a.orders = j.at("orders").get<std::vector<std::string>>();
      a.shuffle_orders = j.at("shuffle_orders").get<bool>();
      a.enc_depths = json_ints(j.at("enc_depths"), "enc_depths");
      a.enc_channels = json_ints(j.at("enc_channels"), "enc_channels");
      a.enc_heads = json_ints(j.at("enc_heads"), "enc_heads");
      a.enc_patch = json_ints(j.at("enc_patch"), "enc_patch");
      a.dec_depths = json_ints(j.at("dec_depths"), "dec_depths");
      a.dec_channels = json_ints(j.at("dec_channels"), "dec_channels");
      a.dec_heads = json_ints(j.at("dec_heads"), "dec_heads");
      a.dec_patch = json_ints(j.at("dec_patch"), "dec_patch");
      a.mlp_ratio = j.at("mlp_ratio").get<double>();
      a.drop_path = j.at("drop_path").get<double>();
      a.attention = j.at("attention").get<std::string>();
      a.crop = j.value("train_crop_m", 0.f);
      check_ptv3_spec(a, source);
      s.arch = a;
    } else {
      throw InputError(source + ": unknown model kind '" + kind + "' (pointnet, pointnet2, minkunet34c, ptv3)");
    }
    s.block = j.value("block_m", 0.f);
    if (!finite_non_negative(s.block)) throw InputError(source + ": block_m must be a non-negative length");
    if (!ok)
      throw InputError(source + ": layer widths and depths must be in [1, 16384] (at most 64 per list), kernels in [1, 9], "
                                "npoint in [1, 2^20], nsample in [1, 4096]");
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": malformed architecture: " + e.what());
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(source, 0) == 0) throw;
    throw InputError(source + ": " + what);
  }
}

}  // namespace trussseg::learn
