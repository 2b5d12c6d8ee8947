# train-dense: the `train-trees` scene with three times the bars, so that structure makes up as
# much of a scan as it does inside a lattice: still loose parallelepipeds only (paper section
# 6.1.2, never a lattice), drawn anew for every scan. Built into trussseg (the build compiles this
# text in), so `--scene train-dense` works without this file.
# Why: structure is 57-70 % of an ortho-test or crossed-test scan's returns (10 to 200 scans)
# against 22 % of a train-trees scan's, and most of it within 5 m of the sensor. The block
# PointNet trained on train-trees found 90-94 % of the structure within 1.5 m of the sensor but
# only 64-81 % at 3-10 m on 5 + 5 Figure 7 scans, and it gave 20 scans of this scene the same picture
# (70.4 % IoU, 92 % precision, 75 % recall at its ROC threshold) as the lattices (72.7 / 73.8 %):
# a block among many bars is what it had not learnt. 300-500 bars within 12 m give 60 % structure
# (20 scans, seed 3). Trees are placed only where they touch no bar, so most stand beyond the bars.
# The shared keys are documented in ortho-test.yaml and train.yaml.
name: train-dense
placement: fixed
redraw_per_scan: true
sensor_clearance: 0.3
sensor_min_height: 0.5
fixed_sensor_position: [0, 0, 1.5]
fixed_sensor_height: [1, 6]
random_bars:
  count: [300, 500]
  length: [1, 6]
  width: [0.1, 0.3]
  distance: [0.5, 12]
  max_elevation: 4.0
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
