#include "trussseg/learn/pointnet2.hpp"

#include <torch/torch.h>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/pointnet2_ops.hpp"

namespace trussseg::learn {

namespace {

/// Points of one level: coordinates (rows, 3), features (rows, C) and per-scan end offsets.
struct Level {
  torch::Tensor xyz, feat;
  std::vector<std::int64_t> offset;
};

std::span<const Eigen::Vector3f> as_points(const torch::Tensor& cpu_xyz, std::int64_t begin, std::int64_t end) {
  const float* data = cpu_xyz.data_ptr<float>() + begin * 3;
  return {reinterpret_cast<const Eigen::Vector3f*>(data), std::size_t(end - begin)};
}

torch::Tensor index_tensor(std::vector<std::int64_t>& v, const torch::Device& device) {
  return torch::from_blob(v.data(), {std::int64_t(v.size())}, torch::kInt64).clone().to(device);
}

}  // namespace

PointNet2Seg::PointNet2Seg(const ModelSpec& model) : spec_(std::get<PointNet2Spec>(model.arch)) {
  const PointNet2Spec& spec = spec_;
  if (spec.sa.empty()) throw InputError("pointnet2: needs at least one set-abstraction level");
  if (spec.fp.size() != spec.sa.size())
    throw InputError("pointnet2: needs one feature-propagation MLP per set-abstraction level");
  std::vector<int> channels{channel_count(model.features)};
  for (std::size_t l = 0; l < spec.sa.size(); ++l) {
    const auto& sa = spec.sa[l];
    if (sa.mlp.empty() || sa.npoint < 1 || sa.nsample < 1 || !(sa.radius > 0))
      throw InputError("pointnet2: set-abstraction level " + std::to_string(l + 1) +
                       " needs npoint >= 1, nsample >= 1, radius > 0 and a non-empty MLP");
    sa_mlp_.push_back(register_module("sa" + std::to_string(l), std::make_shared<SharedMlp>(3 + channels.back(), sa.mlp)));
    channels.push_back(sa.mlp.back());
  }
  fp_mlp_.resize(spec.fp.size());
  int decoded = channels.back();
  for (std::size_t i = spec.fp.size(); i-- > 0;) {
    if (spec.fp[i].empty()) throw InputError("pointnet2: feature-propagation MLP " + std::to_string(i) + " is empty");
    fp_mlp_[i] = register_module("fp" + std::to_string(i), std::make_shared<SharedMlp>(decoded + channels[i], spec.fp[i]));
    decoded = spec.fp[i].back();
  }
  head_ = register_module("head", std::make_shared<SharedMlp>(decoded, spec.head));
  out_ = register_module("out", torch::nn::Linear(head_->out_channels(), 1));
}

torch::Tensor PointNet2Seg::forward(const PointBatch& batch) {
  const torch::Device device = batch.coord.device();
  std::vector<Level> levels{{batch.coord, batch.feat, batch.offset}};

  // Encoder: set abstraction.
  for (std::size_t l = 0; l < spec_.sa.size(); ++l) {
    const SetAbstractionSpec& sa = spec_.sa[l];
    const Level& in = levels.back();
    const torch::Tensor cpu_xyz = in.xyz.detach().to(torch::kCPU).contiguous();
    std::vector<std::int64_t> centre_idx, group_idx, offset;
    for (std::size_t b = 0; b < in.offset.size(); ++b) {
      const std::int64_t b0 = begin_of(in.offset, b), b1 = in.offset[b];
      const auto pts = as_points(cpu_xyz, b0, b1);
      const std::vector<std::int64_t> fps = farthest_point_sample(pts, sa.npoint);
      std::vector<Eigen::Vector3f> centres(fps.size());
      for (std::size_t k = 0; k < fps.size(); ++k) centres[k] = pts[std::size_t(fps[k])], centre_idx.push_back(fps[k] + b0);
      for (std::int64_t g : ball_query(pts, centres, sa.radius, sa.nsample)) group_idx.push_back(g + b0);
      offset.push_back((offset.empty() ? 0 : offset.back()) + std::int64_t(fps.size()));
    }
    const torch::Tensor ci = index_tensor(centre_idx, device), gi = index_tensor(group_idx, device);
    const torch::Tensor centre_xyz = in.xyz.index_select(0, ci);
    const std::int64_t m = centre_xyz.size(0);
    const torch::Tensor rel =
        (in.xyz.index_select(0, gi).view({m, sa.nsample, 3}) - centre_xyz.unsqueeze(1)) / sa.radius;
    const torch::Tensor grouped = torch::cat({rel.view({m * sa.nsample, 3}), in.feat.index_select(0, gi)}, 1);
    const torch::Tensor h = sa_mlp_[l]->forward(grouped).view({m, sa.nsample, -1});
    levels.push_back({centre_xyz, std::get<0>(h.max(1)), offset});
  }

  // Decoder: feature propagation, level L onto L-1, ..., level 1 onto the query points.
  torch::Tensor decoded = levels.back().feat;
  for (std::size_t i = spec_.fp.size(); i-- > 0;) {
    const Level& src = levels[i + 1];
    const torch::Tensor& dst_xyz = i == 0 ? batch.qcoord() : levels[i].xyz;
    const torch::Tensor& dst_feat = i == 0 ? batch.qfeat() : levels[i].feat;
    const std::vector<std::int64_t>& dst_off = i == 0 ? batch.qoffset() : levels[i].offset;
    const torch::Tensor cpu_src = src.xyz.detach().to(torch::kCPU).contiguous();
    const torch::Tensor cpu_dst = dst_xyz.detach().to(torch::kCPU).contiguous();
    std::vector<std::int64_t> idx;
    std::vector<float> w;
    idx.reserve(std::size_t(cpu_dst.size(0)) * 3);
    w.reserve(std::size_t(cpu_dst.size(0)) * 3);
    for (std::size_t b = 0; b < dst_off.size(); ++b) {
      const std::int64_t s0 = begin_of(src.offset, b);
      const ThreeNN nn = three_nn(as_points(cpu_src, s0, src.offset[b]),
                                  as_points(cpu_dst, begin_of(dst_off, b), dst_off[b]));
      for (std::size_t t = 0; t < nn.index.size(); ++t)
        for (int k = 0; k < 3; ++k) idx.push_back(nn.index[t][std::size_t(k)] + s0), w.push_back(nn.weight[t][std::size_t(k)]);
    }
    const std::int64_t t = cpu_dst.size(0);
    const torch::Tensor wt = torch::from_blob(w.data(), {t, 3, 1}, torch::kFloat32).clone().to(device);
    const torch::Tensor it = index_tensor(idx, device);
    // Rows a..b of this level's decoded features (its MLP's batch norms act row by row).
    auto decode = [&, i](const torch::Tensor& source, std::int64_t a, std::int64_t b) {
      const torch::Tensor interpolated =
          (source.index_select(0, it.slice(0, 3 * a, 3 * b)).view({b - a, 3, -1}) * wt.slice(0, a, b)).sum(1);
      return fp_mlp_[i]->forward(torch::cat({interpolated, dst_feat.slice(0, a, b)}, 1));
    };
    // At inference the query level (every point of a scan) goes through the last MLPs a slice of
    // rows at a time: the same rows' values, without the (points x 3 x channels) gather of the
    // whole scan at once (hundreds of MB for an OS1-128 scan).
    constexpr std::int64_t kRowsPerSlice = 8192;
    if (i == 0 && !is_training() && !torch::GradMode::is_enabled() && t > kRowsPerSlice) {
      std::vector<torch::Tensor> logits;
      for (std::int64_t a = 0; a < t; a += kRowsPerSlice)
        logits.push_back(out_->forward(head_->forward(decode(decoded, a, std::min(t, a + kRowsPerSlice)))).squeeze(1));
      return torch::cat(logits, 0);
    }
    decoded = decode(decoded, 0, t);
  }
  return out_->forward(head_->forward(decoded)).squeeze(1);
}

}  // namespace trussseg::learn
