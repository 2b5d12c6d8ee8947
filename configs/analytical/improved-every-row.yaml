# The improved mode on every row of the range image, with its own tuned values: about 0.5 points
# more mean IoU than the default (every second row) for about 1.8x its time (README, "Analytical
# segmentation"). Searched like the default (`trussseg tune`, 40 ortho-test + 40 crossed-test scans
# of seed 77, never the test sets) and rounded. Use: --config configs/analytical/improved-every-row.yaml
mode: improved
row_step: 1
voxel_leaf: 0.115
ransac_threshold: 0.49
normals_k: 10
normals_window: 2
normals_window_candidates: 14  # rows +-2 by columns +-1 on an OS1-128, whose rows are twice as close as its columns
normals_max_distance: 0.7
rg_smoothness_deg: 10.0
rg_curvature_threshold: 0.112
rg_min_cluster_size: 9
bar_max_width: 0.287
support_min_width: 0.94
support_min_fill: 0.586
planarity_max: 0.039
coplanar_tolerance: 0.087
linear_max: 0.069
vote_rounds: 3
density_radius: 0.93
density_min_neighbours: 2
density_reference_range: 5.0
# Tuned before the realistic sensor's stages, which it leaves off (docs/results/mixed-pixels.md).
ground_snap: 0.0
mixed_pixel_filter: false
smooth_window: 0
