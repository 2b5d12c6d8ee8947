#include "trussseg/learn/model.hpp"

#include <algorithm>
#include <cmath>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/pointnet.hpp"
#include "trussseg/learn/pointnet2.hpp"

namespace trussseg::learn {

ModelSpec default_pointnet_spec(FeatureSet f) {
  ModelSpec s;
  s.kind = "pointnet";
  s.features = f;
  return s;
}

ModelSpec default_pointnet2_spec(FeatureSet f, int points, float radius_scale) {
  ModelSpec s;
  s.kind = "pointnet2";
  s.features = f;
  const float radii[4] = {0.1f, 0.2f, 0.4f, 0.8f};
  const std::vector<int> mlps[4] = {{32, 32, 64}, {64, 64, 128}, {128, 128, 256}, {256, 256, 512}};
  int n = points;
  for (int l = 0; l < 4; ++l) {
    n = std::max(1, n / 4);
    s.sa.push_back({n, radii[l] * radius_scale, 32, mlps[l]});
  }
  s.fp = {{128, 128, 128}, {256, 128}, {256, 256}, {256, 256}};
  return s;
}

nlohmann::json to_json(const ModelSpec& s) {
  nlohmann::json j{{"kind", s.kind}, {"features", to_string(s.features)}};
  if (s.kind == "pointnet") {
    j["local_mlp"] = s.pn_local;
    j["global_mlp"] = s.pn_global;
    j["head_mlp"] = s.pn_head;
    j["norm"] = to_string(s.pn_norm);
  } else {
    nlohmann::json sa = nlohmann::json::array();
    for (const auto& l : s.sa)
      sa.push_back({{"npoint", l.npoint}, {"radius", l.radius}, {"nsample", l.nsample}, {"mlp", l.mlp}});
    j["set_abstraction"] = sa;
    j["feature_propagation"] = s.fp;
    j["head_mlp"] = s.pn2_head;
  }
  if (s.block > 0) j["block_m"] = s.block;
  return j;
}

ModelSpec model_spec_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    ModelSpec s;
    s.kind = j.at("kind").get<std::string>();
    s.features = parse_feature_set(j.at("features").get<std::string>());
    if (s.kind == "pointnet") {
      s.pn_local = j.at("local_mlp").get<std::vector<int>>();
      s.pn_global = j.at("global_mlp").get<std::vector<int>>();
      s.pn_head = j.at("head_mlp").get<std::vector<int>>();
      s.pn_norm = parse_norm(j.value("norm", std::string("batch")), source);
    } else if (s.kind == "pointnet2") {
      for (const auto& l : j.at("set_abstraction"))
        s.sa.push_back({l.at("npoint").get<int>(), l.at("radius").get<float>(), l.at("nsample").get<int>(),
                        l.at("mlp").get<std::vector<int>>()});
      s.fp = j.at("feature_propagation").get<std::vector<std::vector<int>>>();
      s.pn2_head = j.at("head_mlp").get<std::vector<int>>();
    } else {
      throw InputError(source + ": unknown model kind '" + s.kind + "' (pointnet, pointnet2)");
    }
    s.block = j.value("block_m", 0.f);
    if (!(s.block >= 0) || !std::isfinite(s.block)) throw InputError(source + ": block_m must be a non-negative length");
    auto positive = [&](const std::vector<int>& v) { return std::all_of(v.begin(), v.end(), [](int w) { return w > 0; }); };
    bool ok = positive(s.pn_local) && positive(s.pn_global) && positive(s.pn_head) && positive(s.pn2_head);
    for (const auto& l : s.sa) ok = ok && positive(l.mlp);
    for (const auto& l : s.fp) ok = ok && positive(l);
    if (!ok) throw InputError(source + ": layer widths must be positive");
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": malformed architecture: " + e.what());
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(source, 0) == 0) throw;
    throw InputError(source + ": " + what);
  }
}

std::shared_ptr<SegmentationNet> make_model(const ModelSpec& spec) {
  if (spec.kind == "pointnet") return std::make_shared<PointNetSeg>(spec);
  if (spec.kind == "pointnet2") return std::make_shared<PointNet2Seg>(spec);
  throw InputError("--model: unknown model '" + spec.kind + "' (pointnet, pointnet2)");
}

}  // namespace trussseg::learn
