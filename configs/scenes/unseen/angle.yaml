# angle-test: an unseen-structure test scene (docs/guide/evaluation.md): configs/scenes/ortho-test.yaml
# with L-angle profiles instead of box bars (`profile: angle`, legs 0.012 m thick, the default),
# every other key as there (documented there). Not a built-in preset: pass the file, `trussseg
# simulate --scene configs/scenes/unseen/angle.yaml`.
name: angle-test
placement: inside_structure
redraw_per_scan: false
sensor_clearance: 0.3
sensor_min_height: 0.5
fixed_sensor_position: [0, 0, 1.5]
structure:
  layout: orthogonal
  size: [10, 8, 18]
  bar_length: 2.0
  bar_width: 0.15
  profile: angle
  labels: face
terrain:
  extent: 70
  cell: 0.5
  amplitude: 0.6
  wavelength: 25
  roughness: 0.03
  flatten_margin: 3.0
trees:
  count: [10, 20]
  height: [4, 12]
  distance: [8, 30]
