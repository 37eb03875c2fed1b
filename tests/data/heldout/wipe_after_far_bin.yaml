schema: 1
name: wipe_after_far_bin
description: Three boxes go into a bin far to the robot's left; then the table is wiped in front.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, -0.1], size_xy_m: [0.25, 0.3]}
bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.15]
    pose: {position_m: [-0.05, 0.55, 0.6]}
objects:
  - name: box_a
    shape: {kind: box, size_m: [0.05, 0.05, 0.06]}
    pose: {position_m: [0.45, -0.15, 0.6]}
    mass_kg: 0.1
  - name: box_b
    shape: {kind: box, size_m: [0.04, 0.08, 0.05]}
    pose: {position_m: [0.6, 0.0, 0.6]}
    mass_kg: 0.1
  - name: box_c
    shape: {kind: box, size_m: [0.05, 0.05, 0.08]}
    pose: {position_m: [0.35, 0.25, 0.6]}
    mass_kg: 0.12
    after: [box_a, box_b]
tools:
  sponge:
    pose: {position_m: [0.3, -0.4, 0.6]}
goals:
  in_bin: {box_a: bin1, box_b: bin1, box_c: bin1}
  clean: {table: table1}
