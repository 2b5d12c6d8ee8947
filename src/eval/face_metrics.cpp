#include "trussseg/eval/face_metrics.hpp"

#include <algorithm>
#include <unordered_map>

#include "trussseg/core/error.hpp"

namespace trussseg {

FaceScore match_faces(std::span<const std::int32_t> face, std::span<const std::uint32_t> label,
                      std::uint32_t min_points, double min_iou) {
  if (face.size() != label.size()) throw InputError("face metrics: predictions and labels differ in size");
  std::unordered_map<std::uint32_t, std::uint32_t> truth_size;
  std::unordered_map<std::int32_t, std::uint32_t> pred_size;
  std::unordered_map<std::uint64_t, std::uint32_t> both;  // (label, face) -> shared points
  for (std::size_t i = 0; i < face.size(); ++i) {
    if (label[i] > 0) ++truth_size[label[i]];
    if (face[i] >= 0) ++pred_size[face[i]];
    if (label[i] > 0 && face[i] >= 0) ++both[std::uint64_t(label[i]) << 32 | std::uint32_t(face[i])];
  }
  FaceScore s;
  s.predicted = pred_size.size();
  std::unordered_map<std::uint32_t, std::size_t> slot;
  for (const auto& [l, n] : truth_size)
    if (n >= min_points) slot.emplace(l, 0);
  for (auto& [l, at] : slot) {
    at = s.truth.size();
    s.truth.push_back({l, -1, truth_size[l], 0.0});
  }
  for (const auto& [key, shared] : both) {
    const auto it = slot.find(std::uint32_t(key >> 32));
    if (it == slot.end()) continue;
    const auto f = std::int32_t(std::uint32_t(key));
    FaceMatch& m = s.truth[it->second];
    const double iou = double(shared) / double(m.truth_points + pred_size[f] - shared);
    if (iou > m.iou) {
      m.iou = iou;
      m.face = iou >= min_iou ? f : -1;
    }
  }
  std::sort(s.truth.begin(), s.truth.end(), [](const FaceMatch& a, const FaceMatch& b) { return a.label < b.label; });
  for (const auto& m : s.truth) s.matched += m.face >= 0;
  s.predicted_matched = s.matched;
  return s;
}

}  // namespace trussseg
