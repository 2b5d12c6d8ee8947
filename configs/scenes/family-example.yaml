# family-example: the structure keys that the structure family (include/trussseg/sim/truss_family.hpp,
# docs/guide/evaluation.md "The structure family") adds to configs/scenes/ortho-test.yaml, on an
# X-braced tapered tower of I-beams with ball nodes, a platform and a roof. Every key not written
# here is as in ortho-test.yaml (documented there). `trussseg simulate --scene configs/scenes/family-example.yaml`.
# A family member by its seed instead: `structure: {family: 5003}` (no other structure key), or
# the scene preset `family-5003` (ortho-test's world around it).
name: family-example
structure:
  # orthogonal | crossed | tower | warren | pratt | k | space. warren, pratt, k: bridge trusses along
  # X (cells: panels, width, height); space: a brace in every face of every cell.
  layout: tower
  size: [6, 6, 16]
  bar_length: 2.0
  bar_width: 0.12
  # box | tube | angle | ibeam | channel; `thickness` (angle, ibeam, channel: plate thickness, 0.012 m)
  profile: ibeam
  thickness: 0.01
  taper: 0.5
  # crossed and tower: single (one brace per face and level, the default) | x (both diagonals)
  braces: x
  # plain (the default) | ball (ball_diameter bar widths, 2) | gusset (grid and bridge layouts:
  # gusset_size bar widths, 3, of gusset_thickness, 0.012 m)
  nodes: ball
  ball_diameter: 2.0
  # Plates, label 0 (background: wider than a gripper closes around), steel for the sensor:
  # walkway_level (-1 = none, the default; a level 0 .. nz: grid layouts one cell wide along Y, tower
  # a platform filling that level's ring), roof (false), plate_thickness (0.02 m).
  walkway_level: 4
  roof: true
  plate_thickness: 0.02
  labels: face
