# The wofine preset before it took the authors' values (docs/results/peer-rs-seg.md, stage analysis).
mode: wofine
voxel_leaf: 0.1
ransac_threshold: 0.5
density_count_all: false
