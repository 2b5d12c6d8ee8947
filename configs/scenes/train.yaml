# train: training scenes after the paper's section 6.1.2: loose parallelepipeds ("bars") of random
# length, width and pose (standing, lying or leaning) within 10 m of a fixed sensor, plus trees,
# on outdoor ground. A new scene is drawn for every scan. Built into trussseg (the build compiles
# this text in), so `--scene train` works without this file.
# Dense on purpose: 60-120 bars put about 35 % of the returns on bars (15-30 bars within 15 m gave
# 6 %): closer to a sensor inside a lattice (60-70 % structure in ortho-test / crossed-test)
# without ever showing a lattice. PointNet++ trained 10 epochs on 240 such scans reached 84 % /
# 76 % mean IoU on 10 ortho-test / crossed-test scans, against 71 % / 59 % after 12 epochs on 200
# of the sparse scenes (docs/learning.md).
# The shared keys are documented in ortho-test.yaml.
name: train
placement: fixed
redraw_per_scan: true
sensor_clearance: 0.3
sensor_min_height: 0.5
# The sensor, 1.5 m above the ground at the origin.
fixed_sensor_position: [0, 0, 1.5]
random_bars:
  # Number of bars per scene, drawn uniformly in [min, max] (fewer if they do not fit).
  count: [60, 120]
  # Bar length range (m).
  length: [1, 6]
  # Bar section side range (m).
  width: [0.1, 0.3]
  # Horizontal distance range of the bars from the sensor (m).
  distance: [0.5, 10]
  # Lying bars rest on the ground or, half of them, float up to this height above it (m).
  max_elevation: 3.0
  # true: lying bars on the ground touch it (no 5 cm gap) and half lie face down (false: any spin).
  ground_contact: false
  # Half-side of a square of flat ground around the sensor, as under a structure (m; 0 = none).
  flat_pad: 0
  # box only: the paper's parallelepipeds.
  profile: box
  # face | bar, as for a structure.
  labels: face
terrain:
  extent: 60
  cell: 0.5
  amplitude: 0.6
  wavelength: 25
  roughness: 0.03
  flatten_margin: 3.0
trees:
  count: [5, 15]
  height: [4, 12]
  distance: [3, 25]
