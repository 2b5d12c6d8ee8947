#pragma once
// Turning prepared scans into network input: fixed-size sampling, augmentation, centring.
#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "trussseg/learn/batch.hpp"
#include "trussseg/learn/features.hpp"

namespace trussseg::learn {

/// `n` indices of valid points: a random subset without repetition, or, for scans with fewer valid
/// points, all of them plus random repeats. Throws InputError for n < 1.
std::vector<std::int64_t> sample_points(const ScanData& scan, int n, std::mt19937_64& rng);
/// The same for a subset of the scan's valid points (a block's members); `name` for messages.
/// Without `repeat`, a pool of fewer than n points is returned whole: blocks far from the sensor
/// hold a handful of points, and repeating them to n would cost a full block's pass each.
std::vector<std::int64_t> sample_from(const std::vector<std::int64_t>& pool, int n, std::mt19937_64& rng,
                                      const std::string& name, bool repeat = true);

/// Augmentation of one training scan (paper §6.1.2 leaves it open; both are optional flags).
struct Augmentation {
  float yaw = 0;     ///< rotation about the vertical (z) axis through the sensor (rad)
  float jitter = 0;  ///< standard deviation of Gaussian noise added to each coordinate (m)
};

/// Accumulates scans into a PointBatch and the 0/1 truth of its query points.
class BatchBuilder {
 public:
  BatchBuilder(FeatureSet features, bool centred) : features_(features), centred_(centred) {}
  /// Encoder points `encoder`, query points `query` (empty: the same as the encoder points, which is
  /// how training runs). Coordinates are taken relative to `origin` (a block's centre; the sensor
  /// for whole scans) before the augmentation's rotation, which thus turns about the origin's
  /// vertical. With centring, the encoder points' centroid is then subtracted from both and the V
  /// feature is the centred coordinate too.
  void add(const ScanData& scan, const std::vector<std::int64_t>& encoder, const std::vector<std::int64_t>& query,
           const Augmentation& aug, std::mt19937_64& rng, const Eigen::Vector3f& origin = Eigen::Vector3f::Zero());
  PointBatch batch() const;
  /// (Q) float truth of the query points; requires labelled scans.
  torch::Tensor truth() const;

 private:
  FeatureSet features_;
  bool centred_;
  bool separate_query_ = false;
  std::vector<float> coord_, feat_, qcoord_, qfeat_, truth_;
  std::vector<std::int64_t> offset_, qoffset_;
};

}  // namespace trussseg::learn
