# One RGB-D view (io/rgbd_view.h; docs/predictions.md, "Your own images").
# K row-major, pixel centres at integers; X_BC the camera pose in the bin frame B
# [x, y, z, qw, qx, qy, qz] (m); the pod's interior box and lip (m).
K: [3.25, 0, 1.5, 0, 3.25, 1, 0, 0, 1]
X_BC: [-0.34, 0.01, 0.21, 1, 0, 0, 0]
pod:
  width: 0.26
  height: 0.25
  depth: 0.28
  wall_thickness: 0.004
  lip_height: 0.035
  lip_thickness: 0.006
# depth_scale (not given: depth.npy is read in metres, or without it depth.png in
# 0.0001 m units) would be the metres per unit of the depth file read.
