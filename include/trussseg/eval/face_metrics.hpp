#pragma once
// Face instances against per-point truth labels (one label per face, 0 = background): each true
// face with enough points is matched to the predicted face of point IoU >= min_iou with it (above
// 0.5 a match is unique both ways).
#include <cstdint>
#include <span>
#include <vector>

namespace trussseg {

struct FaceMatch {
  std::uint32_t label = 0;   ///< the true face
  std::int32_t face = -1;    ///< the predicted face matched to it, -1 if none
  std::uint32_t truth_points = 0;
  double iou = 0;            ///< of the best predicted face, matched or not
};

struct FaceScore {
  std::vector<FaceMatch> truth;  ///< every true face with >= min_points points, by label
  std::size_t matched = 0;       ///< of them, matched
  std::size_t predicted = 0;     ///< predicted faces
  std::size_t predicted_matched = 0;
};

/// `face[i]`: predicted face of point i (-1 none); `label[i]`: its true face (0 none). Throws
/// InputError if the sizes differ.
FaceScore match_faces(std::span<const std::int32_t> face, std::span<const std::uint32_t> label,
                      std::uint32_t min_points = 50, double min_iou = 0.5);

}  // namespace trussseg
