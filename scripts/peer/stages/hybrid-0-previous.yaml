# The hybrid preset before it took the authors' values (docs/results/peer-rs-seg.md, stage analysis).
mode: hybrid
voxel_leaf: 0.1
ransac_threshold: 0.5
normals_k: 10
normals_whole_cloud: false
rg_k: 0
rg_seed_normal: false
rg_smoothness_deg: 5.0
rg_curvature_threshold: 0.05
rg_min_cluster_size: 10
rg_max_cluster_size: 1000000
ratio_threshold: 0.3
magnitude_threshold: 0.5
density_count_all: false
