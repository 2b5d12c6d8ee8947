#include "trussseg/learn/input.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>

#include "trussseg/core/error.hpp"

namespace trussseg::learn {

std::vector<std::int64_t> sample_points(const ScanData& scan, int n, std::mt19937_64& rng) {
  return sample_from(scan.valid, n, rng, scan.name);
}

std::vector<std::int64_t> sample_from(const std::vector<std::int64_t>& pool, int n, std::mt19937_64& rng,
                                      const std::string& name, bool repeat) {
  if (n < 1) throw InputError("--points: must be at least 1");
  if (pool.empty()) throw InputError(name + ": no finite point");
  std::vector<std::int64_t> out;
  const std::size_t want = std::size_t(n);
  if (pool.size() >= want) {
    // Partial Fisher-Yates: only the first `want` positions are drawn.
    out = pool;
    for (std::size_t i = 0; i < want; ++i) {
      std::uniform_int_distribution<std::size_t> pick(i, out.size() - 1);
      std::swap(out[i], out[pick(rng)]);
    }
    out.resize(want);
  } else {
    out = pool;
    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
    while (repeat && out.size() < want) out.push_back(pool[pick(rng)]);
  }
  return out;
}

void BatchBuilder::add(const ScanData& scan, const std::vector<std::int64_t>& encoder,
                       const std::vector<std::int64_t>& query, const Augmentation& aug, std::mt19937_64& rng,
                       const Eigen::Vector3f& origin) {
  if (encoder.empty()) throw InputError(scan.name + ": no point to encode");
  const bool has_query = !query.empty();
  if (offset_.empty()) separate_query_ = has_query;
  if (has_query != separate_query_) throw std::logic_error("BatchBuilder: mixed query modes in one batch");

  const Eigen::Matrix3f rot = Eigen::AngleAxisf(aug.yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  std::normal_distribution<float> noise(0.f, aug.jitter > 0 ? aug.jitter : 1.f);
  auto transform = [&](const std::vector<std::int64_t>& idx) {
    std::vector<Eigen::Vector3f> p(idx.size());
    for (std::size_t r = 0; r < idx.size(); ++r) {
      p[r] = rot * (scan.xyz[std::size_t(idx[r])] - origin);
      if (aug.jitter > 0) p[r] += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    }
    return p;
  };
  std::vector<Eigen::Vector3f> enc = transform(encoder);
  std::vector<Eigen::Vector3f> qry = has_query ? transform(query) : std::vector<Eigen::Vector3f>{};
  if (centred_) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& p : enc) sum += p.cast<double>();
    const Eigen::Vector3f centre = (sum / double(enc.size())).cast<float>();
    for (auto& p : enc) p -= centre;
    for (auto& p : qry) p -= centre;
  }
  auto append = [&](const std::vector<std::int64_t>& idx, const std::vector<Eigen::Vector3f>& p,
                    std::vector<float>& coord, std::vector<float>& feat, std::vector<std::int64_t>& offset) {
    for (const auto& q : p) coord.insert(coord.end(), {q.x(), q.y(), q.z()});
    const std::vector<float> f = assemble_features(scan, idx, features_, &p, rot);
    feat.insert(feat.end(), f.begin(), f.end());
    offset.push_back((offset.empty() ? 0 : offset.back()) + std::int64_t(idx.size()));
  };
  append(encoder, enc, coord_, feat_, offset_);
  if (has_query) append(query, qry, qcoord_, qfeat_, qoffset_);
  if (!scan.truth.empty()) {
    for (std::int64_t i : has_query ? query : encoder) truth_.push_back(scan.truth[std::size_t(i)] > 0 ? 1.f : 0.f);
  }
}

namespace {
torch::Tensor to_tensor(const std::vector<float>& v, std::int64_t cols) {
  const std::int64_t rows = cols > 0 ? std::int64_t(v.size()) / cols : 0;
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}
}  // namespace

PointBatch BatchBuilder::batch() const {
  const int c = channel_count(features_);
  PointBatch b;
  b.coord = to_tensor(coord_, 3);
  b.feat = to_tensor(feat_, c);
  b.offset = offset_;
  if (separate_query_) {
    b.query_coord = to_tensor(qcoord_, 3);
    b.query_feat = to_tensor(qfeat_, c);
    b.query_offset = qoffset_;
  }
  return b;
}

torch::Tensor BatchBuilder::truth() const {
  return torch::from_blob(const_cast<float*>(truth_.data()), {std::int64_t(truth_.size())}, torch::kFloat32).clone();
}

PointBatch PointBatch::to(const torch::Device& device) const {
  PointBatch b = *this;
  b.coord = coord.to(device);
  b.feat = feat.to(device);
  if (has_query()) {
    b.query_coord = query_coord.to(device);
    b.query_feat = query_feat.to(device);
  }
  return b;
}

}  // namespace trussseg::learn
