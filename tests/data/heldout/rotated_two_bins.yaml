schema: 1
name: rotated_two_bins
description: Turned objects, a turned bin, two bins and a partial order.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.55, 0.0], size_xy_m: [0.22, 0.22]}
bins:
  - name: left_bin
    size_m: [0.28, 0.22, 0.12]
    pose: {position_m: [0.2, 0.48, 0.6], quat_xyzw: [0.0, 0.0, 0.3826834, 0.9238795]}
  - name: right_bin
    size_m: [0.28, 0.28, 0.14]
    pose: {position_m: [0.2, -0.5, 0.6]}
objects:
  - name: long_box
    shape: {kind: box, size_m: [0.04, 0.11, 0.05]}
    pose: {position_m: [0.5, 0.2, 0.6], quat_xyzw: [0.0, 0.0, 0.5, 0.8660254]}
    mass_kg: 0.1
  - name: flat_box
    shape: {kind: box, size_m: [0.09, 0.05, 0.03]}
    pose: {position_m: [0.6, -0.05, 0.6], quat_xyzw: [0.0, 0.0, -0.3826834, 0.9238795]}
    mass_kg: 0.08
    after: [long_box]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.65, size_m: [0.058, 0.084, 0.07]}
    pose: {position_m: [0.42, -0.22, 0.6], quat_xyzw: [0.0, 0.0, 0.7071068, 0.7071068]}
    mass_kg: 0.12
tools:
  sponge:
    pose: {position_m: [0.35, -0.28, 0.6]}
goals:
  in_bin: {long_box: left_bin, flat_box: right_bin, mug: left_bin}
  clean: {table: table1, after: [flat_box]}
