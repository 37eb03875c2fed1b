schema: 1
name: robot_facing_away
description: The robot stands at the table's far edge, turned by half a turn; the table lies behind it.
robot:
  model: franka_panda
  base_pose: {position_m: [0.5, 0.0, 0.75], quat_xyzw: [0.0, 0.0, 1.0, 0.0]}
table:
  name: table1
  size_m: [1.2, 1.2, 0.05]
  pose: {position_m: [0.0, 0.0, 0.75]}
  wipe_area: {center_xy_m: [0.05, 0.05], size_xy_m: [0.2, 0.2]}
bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.12]
    pose: {position_m: [0.2, 0.38, 0.75]}
objects:
  - name: cube
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.05, -0.2, 0.75]}
    mass_kg: 0.1
  - name: can
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.1}
    pose: {position_m: [-0.05, 0.1, 0.75]}
    mass_kg: 0.12
tools:
  sponge:
    pose: {position_m: [0.15, -0.35, 0.75]}
goals:
  in_bin: {cube: bin1, can: bin1}
  clean: {table: table1}
