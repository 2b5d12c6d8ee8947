# Parameters of trussseg_node (loaded into its private namespace by launch/trussseg.launch).
# Every key is optional; the values here are the defaults.

# Topic of the sensor_msgs/PointCloud2 clouds to segment (the Ouster driver's default topic).
input: /os1_cloud_node/points

# analytical: the coarse-to-fine method (fast, no model); learned: PointNet / PointNet++.
method: analytical

# Analytical mode: improved (the default), or one of the paper's Table 3 variants: ratio,
# magnitude, hybrid, wofine, wocoarse_ratio, wocoarse_magnitude, wocoarse_hybrid.
# Empty: the config file's mode, else improved.
mode: ""

# Analytical YAML config (configs/analytical/default.yaml documents every key); empty: the mode's
# own values. A relative path is looked up in the node's working directory (ROS_HOME under
# roslaunch), then in the package's directory (configs/analytical/hybrid.yaml works).
config: ""

# Which points are no returns (background), for either method: auto (NaN, and points at exactly
# the origin, as Ouster's older driver sends them), nan (NaN only) or zero (auto's, and points
# whose range field is 0).
no_return: auto

# Learned method only: model directory (e.g. models/pointnet2-vnc: a relative path is looked up in
# the working directory, then in the package's), decision threshold (pr, roc or a value in [0, 1]),
# device (cpu or cuda[:N]), matrix products (fp32 or bf16; empty: the model's own), samples and
# passes per scan (0: the model's own).
model: ""
threshold: pr
device: cpu
precision: ""
points: 0
votes: 0

# Staggered Ouster clouds (the driver publishing the sensor's own column order): the rows' column
# shifts, the sensor metadata's pixel_shift_by_row (one per row, or a pattern repeated down the
# rows, e.g. [12, 4, -4, -12]), or the metadata JSON to read them from. Each cloud is destaggered
# to segment; ~segmented keeps the input's order. Empty: the clouds are destaggered already.
pixel_shift_by_row: []
sensor_metadata: ""
