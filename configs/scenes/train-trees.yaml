# train-trees: the `train` scene with fewer bars, more and closer trees, and the sensor at any
# height from 1 to 6 m: still loose parallelepipeds only (paper section 6.1.2, never a lattice),
# but with trees seen between and beyond the bars, and bars seen from above. A new scene is drawn
# for every scan. Built into trussseg (the build compiles this text in), so `--scene train-trees`
# works without this file.
# Why: trees are placed only where they touch no bar, so among `train`'s 60-120 bars within 10 m
# almost none find room: 0.2 % of a `train` scan's returns are trees within 12 m of the sensor,
# against 1.8 % in ortho-test, where a sensor inside the lattice sees trees through its openings.
# Those trees were PointNet++'s main false positives on ortho-test (docs/learning.md). 40-100
# bars within 10 m and 15-30 trees from 2 m gave 2.6 % such returns and 27 % structure (20 scans,
# seed 11, sensor at 1.5 m); with the keys below, 21 % structure, 16 % of it beyond 10 m.
# The sensor height: a test sensor is anywhere inside the lattice, often metres above its bottom
# bars, which lie on the ground; `train` only ever looks from 1.5 m. PointNet++ fine-tuned on the
# 1.5 m version of this scene missed 48 % of those bottom-bar returns in a crossed-test scan (sensor
# at 3 m) and almost none above 0.5 m (docs/learning.md).
# The shared keys are documented in ortho-test.yaml and train.yaml.
name: train-trees
placement: fixed
redraw_per_scan: true
sensor_clearance: 0.3
sensor_min_height: 0.5
fixed_sensor_position: [0, 0, 1.5]
fixed_sensor_height: [1, 6]
random_bars:
  # Out to 14 m (train: 10 m), more bars to keep the near ones as dense: a test lattice reaches
  # beyond 10 m from a sensor inside it, and PointNet++ trained on bars within 10 m found 41-47 %
  # of the structure returns beyond 10 m in crossed-test, against 99 % at 0.5-10 m.
  count: [60, 160]
  length: [1, 6]
  width: [0.1, 0.3]
  distance: [0.5, 14]
  max_elevation: 4.0
  # Lying bars on the ground touch it, half of them face down, and the ground is flat within 5 m
  # of the sensor: a test lattice's bottom chords lie face down on its flat pad, and they were
  # most of PointNet++'s misses on crossed-test (77 % recall below 0.5 m within 5 m of the sensor,
  # 99 % above; docs/learning.md). `train` keeps the defaults: false, 0 (a 5 cm gap, any spin,
  # undulating ground).
  ground_contact: true
  flat_pad: 5
  profile: box
  labels: face
terrain:
  extent: 60
  cell: 0.5
  amplitude: 0.6
  wavelength: 25
  roughness: 0.03
  flatten_margin: 3.0
trees:
  count: [15, 30]
  height: [4, 12]
  distance: [2, 20]
