#pragma once
// A map of bar faces fused over many posed scans: what a climbing robot plans footholds on.
// Each map face is a plane with a rectangle on it and a few numbers, about 80 bytes whatever the
// points behind it, so a map of a whole structure is kilobytes where its scans are gigabytes.
//
// Fusion: each scan face, moved into the world frame by its scan's pose, joins the map face that
// faces the same way, lies in the same plane, overlaps it across the axis and touches it along the
// axis; the two are merged (point-weighted plane and width, the union of their extents along the
// axis, one view more), and map faces the grown one now overlaps merge into it. Otherwise it is a
// new map face. Candidates come from a hash grid over the
// cells the faces' axes pass through, so a scan costs time in proportion to its faces.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "trussseg/faces/face.hpp"

namespace trussseg {

struct MapFace {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  ///< middle of the rectangle (world frame)
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ(); ///< unit, the side the sensors saw
  Eigen::Vector3f axis = Eigen::Vector3f::UnitX();   ///< unit, along the length
  float width = 0, length = 0;                       ///< across and along the axis (m)
  float residual = 0;                                ///< point-weighted RMS distance to the plane (m)
  std::uint32_t views = 0;                           ///< scans that saw it (at most the map's): the confidence
  std::uint64_t points = 0;                          ///< points behind it over all views
  std::int32_t bar = -1;                             ///< an id shared by the faces of one bar (not an index)
  FaceShape shape = FaceShape::Planar;
};

/// Bars of the map: faces that some scan saw on one bar.
struct MapBar {
  std::int32_t id = -1;
  std::vector<std::int32_t> faces;  ///< indices into FaceMap::faces()
};

struct FaceMapConfig {
  /// Same way: normals within this angle (deg). A face's normal from 50 points is good to a degree
  /// or two; the faces of a box differ by 90.
  float max_normal_angle_deg = 15.0f;
  /// Same plane: the scan face's centre at most this far from the map face's plane (m). The
  /// opposite face of a 5 cm bar is 5 cm away and faces the other way.
  float max_plane_distance = 0.03f;
  /// Across the axis: centres at most this fraction of the wider face apart.
  float max_across_offset = 0.5f;
  /// Along the axis: the two extents overlap by at least this (m); collinear faces of two bars
  /// meet end to end at a node (overlap <= 0) and stay two faces.
  float min_overlap = 0.05f;
  /// Scan faces with fewer points are not fused: small pieces at bar ends and edges, whose normals
  /// are off by 10-20 deg, otherwise stay in the map as extra faces (80: chosen on a validation
  /// world, docs/results/faces.md).
  std::uint32_t min_points = 80;
  /// Hash grid cell (m).
  float cell = 0.5f;
};

class FaceMap {
 public:
  explicit FaceMap(const FaceMapConfig& config = {});

  /// Fuses one scan's faces (sensor frame) seen from `sensor_to_world`; a Face's `bar` (an index
  /// into that scan's bars) joins the map faces of one bar. Throws InputError for a non-finite pose.
  void add_scan(std::span<const Face> faces, const Eigen::Isometry3f& sensor_to_world);
  /// Replaces the map's contents (reading a map back); the grid is rebuilt.
  void assign(std::vector<MapFace> faces);

  const std::vector<MapFace>& faces() const { return faces_; }
  /// The bars: faces with the same bar id, in order of their first face.
  std::vector<MapBar> bars() const;
  std::size_t scans() const { return scans_; }
  /// Bytes the map holds: faces and grid.
  std::size_t memory_bytes() const;
  const FaceMapConfig& config() const { return config_; }

 private:
  /// The map face (not `self`) that `f` belongs to, -1 if none.
  std::int32_t find_match(const MapFace& f, std::int32_t self) const;
  /// Merges `f` into map face `id` (copy `f` first if it is a map face itself).
  void merge(std::int32_t id, const MapFace& f);
  void index(std::int32_t id);
  std::int32_t join_bars(std::int32_t a, std::int32_t b);

  FaceMapConfig config_;
  std::vector<MapFace> faces_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> grid_;
  std::vector<std::int32_t> bar_parent_;  ///< union-find over bar ids
  std::size_t scans_ = 0;
};

}  // namespace trussseg
