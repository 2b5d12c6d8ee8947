# Analytical segmenter parameters (trussseg). Every key is optional: `mode` selects the
# base preset, the other keys override it.
mode: hybrid
coarse: true  # run the coarse step (voxel grid + RANSAC support plane)
fine: true  # run the fine step (region growing + region test)
density: true  # run the density filter on the structure points
row_step: 1  # organized input: segment every row_step-th row, the rest from their nearest segmented pixel (1 = all)
voxel_leaf: 0.15  # voxel side of the RANSAC input (m); paper modes 0.15
ransac_threshold: 0.8  # plane inlier distance = ground slab half-thickness (m); paper modes 0.8
ransac_iterations: 1000  # RANSAC hypotheses (fixed count)
ransac_seed: 42  # RANSAC sampler seed
ransac_score_sample: 0  # score hypotheses on at most this many voxels (0 = all)
ransac_refine: true  # least-squares refit on the inliers
plane_to_densest_layer: false  # improved: move the plane onto the densest layer of the slab
normals_k: 30  # neighbours (point included) for normals, and for region growing unless rg_k
normals_window: 3  # organized input: half-size of the neighbour window (pixels)
normals_max_distance: 0.5  # organized input: farthest window neighbour (m)
normals_window_candidates: 0  # organized input: search only this many angularly nearest window pixels (0 = whole window)
normals_whole_cloud: true  # normals from neighbourhoods over every point, not only the fine step's domain (authors' code)
rg_k: 20  # region growing neighbours (point included) within the domain; 0 = the normals' lists
rg_seed_normal: true  # region growing compares with the region's seed normal (PCL smooth mode off, authors' code)
rg_smoothness_deg: 25.0  # max angle between neighbouring normals in a region (deg)
rg_curvature_threshold: 1.0  # curvature above which a point does not propagate
rg_min_cluster_size: 15  # smaller regions are dropped (points)
rg_max_cluster_size: 1000000  # larger regions are dropped (points)
cluster_check: hybrid  # region test: ratio | magnitude | hybrid
ratio_threshold: 0.3  # accept a region if lambda1/lambda2 <= this; paper modes 0.3 (wocoarse 0.075)
magnitude_threshold: 1.4  # accept a region if its main-axis extent < this (m); paper modes 1.4 (wocoarse 2)
density_radius: 0.25  # density filter radius (m); paper modes 0.25
density_min_neighbours: 10  # other structure points (any, density_count_all) needed in the radius; paper modes 10
density_reference_range: 0.0  # range-aware density: required count falls as (ref/range)^2 beyond this range (m); 0 = fixed
density_min_floor: 2  # lowest required count far away (range-aware only)
density_count_all: true  # density filter counts every point in the radius, not only structure points (authors' code)
shape_classifier: false  # improved: classify regions by shape instead of the coarse slab
bar_max_width: 0.45  # improved: widest bar face (m)
support_min_width: 1.0  # improved: narrowest support surface (m)
support_min_fill: 0.0  # improved: min filled fraction of a support surface's rectangle (0 = off)
planarity_max: 0.02  # improved: max out-of-plane spread of a bar face (m)
vote_rounds: 2  # improved: label propagation rounds for points outside any region
linear_max: 0.05  # improved: neighbourhoods with lambda1/lambda2 below this give no normal
component_filter: true  # improved: drop connected groups dominated by non-bar regions (trees)
coplanar_tolerance: 0.05  # improved: regions parallel to and within this distance of the support plane are support (m)
line_min_rise: 0.5  # improved: a line-like point whose |cos| with the support normal is above this is a bar (0.5: rises > 30 deg)
parallel_min_cos: 0.906  # improved: a region is parallel to the support plane above this |cos| of the normals (0.906 = cos 25 deg)
ground_like_slab_factor: 2.0  # improved: parallel regions within this many ransac_threshold of the plane skip the support_min_fill test
vote_parallel_min_cos: 0.9  # improved: vote: a point lies like the support above this |cos| of its normal with the plane's
vote_ground_factor: 2.0  # improved: vote: ... and within this many coplanar_tolerance of the plane (then the majority decides)
fill_cell: 0.3  # improved: cell side of the support_min_fill grid (m)
support_min_interior: 0  # improved: ... or support when this fraction of its filled cells have all 8 neighbours filled (plates; 0 = off)
