#pragma once
// Synthetic lattice structures (paper section 6.1.1) plus a tapered tower, bridge trusses (Warren,
// Pratt, K) and a space frame; bars of five profiles, plain, ball or gusset-plate nodes, and
// non-bar plates (walkways, roofs). truss_family.hpp draws all of these from a seed.
//
// Frame: the structure's footprint is centred on x = y = 0 and its lowest surface is at z = 0.
// In the orthogonal and crossed layouts bars never overlap at shared nodes: vertical bars run
// through the nodes (each node's cube belongs to the vertical bar above it, the top node to the
// top bar), horizontal bars stop at the vertical bars' faces, and braces are shortened until their
// whole section clears the node's bars. So no surface of one bar lies inside or on top of
// another's, and a visible point has exactly one face it can belong to. A small triangular gap is
// left at each brace end. In the tower the legs are inclined, so rings and braces are shortened by
// the same rule only approximately and may dip a few millimetres into a leg (never coplanar with
// it, so a visible point still lies on the face it is labelled with). X-braces: the second brace
// of each X is split at the crossing, its halves stopping at the first brace's faces. Bridge
// trusses (Warren, Pratt, K) are two vertical trusses along X (at y = min and max of the grid)
// joined by cross beams at every bottom and top node; where a Warren node has no vertical, the
// chords meet end to end at the node's centre.
//
// Label rule (what a climbing robot can attach to): every bar, ball node and gusset plate is
// structure (labels 1 .. label_count); plates (walkways, roofs) are label 0 like the ground: they
// are wider than any gripper closes around and lie where the analytical method looks for support
// surfaces. Plates are steel for the sensor's reflectivity all the same (Truss::mesh.materials).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "trussseg/sim/bar.hpp"
#include "trussseg/sim/mesh.hpp"

namespace trussseg {

enum class TrussLayout {
  Orthogonal,  ///< bars along X, Y and Z between the nodes of a regular grid
  Crossed,     ///< orthogonal plus one brace per cell of the four vertical side faces, alternating
  Tower,       ///< four legs converging upward, a horizontal ring per level, one brace per face and level
  Warren,      ///< bridge: chords, cross beams, alternating diagonals, verticals only at the two ends
  Pratt,       ///< bridge: verticals at every node, diagonals falling toward mid-span
  KTruss,      ///< bridge: verticals at every node, two diagonals from each inner vertical's mid-height
  Space,       ///< orthogonal plus one brace in every face of every cell (horizontal faces too), alternating
};

/// Braces per braced face: one diagonal, or both (an X).
enum class BraceStyle { Single, X };
/// What stands at the nodes besides the bars' own ends.
enum class NodeType {
  Plain,   ///< nothing: the bars meet (the paper's structures)
  Ball,    ///< a sphere of ball_diameter x bar width around every node (space-frame ball joints)
  Gusset,  ///< a plate in the face's mid-plane at every node where a brace ends (grid and bridge layouts)
};

/// Parse "orthogonal" | "crossed" | "tower" | "warren" | "pratt" | "k" | "space"; throws
/// InputError naming `what`.
TrussLayout parse_truss_layout(const std::string& name, const std::string& what);
const char* to_string(TrussLayout l);
/// Parse "single" | "x"; "plain" | "ball" | "gusset". Throw InputError naming `what`.
BraceStyle parse_brace_style(const std::string& name, const std::string& what);
NodeType parse_node_type(const std::string& name, const std::string& what);
const char* to_string(BraceStyle b);
const char* to_string(NodeType n);

struct TrussParams {
  TrussLayout layout = TrussLayout::Orthogonal;
  /// Cells per axis (>= 1 each). Orthogonal/crossed: grid cells along X, Y, Z. Tower: only Z is
  /// used (levels); the base is `tower_base`.
  Eigen::Vector3i cells{1, 1, 1};
  /// Node spacing = length of the axis-aligned bars between node centres (m). 2.0 m as in the paper.
  float bar_length = 2.0f;
  BarSection section;
  LabelMode labels = LabelMode::Face;
  /// Tower only: base sides along X and Y (m), node centre to node centre.
  Eigen::Vector2f tower_base{6.0f, 6.0f};
  /// Tower only: top sides / base sides. 0.4 gives the silhouette of a small lattice mast.
  float tower_taper = 0.4f;
  /// Crossed and tower layouts: one brace per braced face and level, or an X.
  BraceStyle braces = BraceStyle::Single;
  NodeType nodes = NodeType::Plain;
  /// Ball nodes: sphere diameter / bar width. 2 clears the node cube of a box bar (diagonal 1.73).
  float ball_diameter = 2.0f;
  /// Gusset plates: side of the square plate / bar width, and its thickness (m).
  float gusset_size = 3.0f;
  float gusset_thickness = 0.012f;
  /// A walkway (plate one cell wide along Y, the whole length along X, resting on the bars of
  /// level `walkway_level`; tower: a platform filling the ring of that level); -1: none.
  int walkway_level = -1;
  /// A roof plate over the whole top level (tower: over the top ring).
  bool roof = false;
  /// Thickness of walkway and roof plates (m).
  float plate_thickness = 0.02f;
};

/// Cells for an overall size: each axis is round(size / bar_length), and must come out >= 1
/// (a size is thus rounded to the nearest whole number of bars). Throws InputError naming `what`.
Eigen::Vector3i cells_for_size(const Eigen::Vector3f& size, float bar_length, const std::string& what);

/// Throws InputError naming `what` (e.g. "--bar-width" style prefixes are the caller's: the
/// message names the field, "bar_width", "cells", ...) if the parameters make no structure.
void validate_truss_params(const TrussParams& p, const std::string& what);

struct Truss {
  /// Labels 1 .. label_count on bars and nodes, 0 on plates; materials explicit (all steel) when
  /// there are plates, empty otherwise.
  TriangleMesh mesh;
  std::vector<Bar> bars;    ///< in the order their labels were handed out
  /// The non-bar parts (balls, gussets, plates) as segments, for the sensor's clearance: a ball is
  /// one segment of zero length, a plate a row of segments 0.1 m apart.
  std::vector<BarSegment> parts;
  std::size_t balls = 0, gussets = 0, plates = 0;
  std::uint32_t label_count = 0;
  Eigen::AlignedBox3f bounds;  ///< of all vertices
};

/// Builds the structure (deterministic; validates `p` first).
Truss generate_truss(const TrussParams& p);

}  // namespace trussseg
