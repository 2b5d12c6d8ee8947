#pragma once
// The nearest candidates of a run of range-image pixels at once: the selection step of the window
// kNN (neighbourhood.cpp), one pixel a vector lane.
#include <cstddef>
#include <cstdint>

namespace trussseg::detail {

/// Pixels a call, candidates per pixel and nearest kept at the most.
constexpr int kNearestLanes = 16;
constexpr int kNearestMaxCandidates = 64;
constexpr int kNearestMaxKeep = 16;

/// For the pixels c + l, l < kNearestLanes, whose squared distance to candidate s is
/// dist[s][c + l] (s < candidates): bit s of mask[l] is set for the `keep` nearest candidates
/// within max_d2 (NaN fails), ties to the lower s, as a stable sort by distance would take them.
/// threshold[l] is the keep-th smallest distance within max_d2 (infinity with fewer); where
/// several candidates lie at it, mask[l] holds all of them, and the caller drops the highest s.
/// marked[l] is the number of bits set in mask[l] (the baseline ISA has no popcount instruction).
void nearest_candidates(const float* const* dist, std::size_t c, int candidates, int keep, float max_d2,
                        std::uint64_t* mask, std::uint32_t* marked, float* threshold);

}  // namespace trussseg::detail
