schema: 1
name: cans_and_bottle
description: Solid cylinders of several sizes, among them an ordinary 10 cm can.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.55, 0.0], size_xy_m: [0.2, 0.2]}
bins:
  - name: bin1
    size_m: [0.32, 0.32, 0.16]
    pose: {position_m: [0.1, 0.5, 0.6]}
objects:
  - name: can
    shape: {kind: cylinder, radius_m: 0.033, height_m: 0.1}
    pose: {position_m: [0.5, -0.2, 0.6]}
    mass_kg: 0.15
  - name: bottle
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.18}
    pose: {position_m: [0.62, 0.18, 0.6]}
    mass_kg: 0.2
  - name: thin_can
    shape: {kind: cylinder, radius_m: 0.02, height_m: 0.07}
    pose: {position_m: [0.4, 0.1, 0.6]}
    mass_kg: 0.06
tools:
  sponge:
    pose: {position_m: [0.3, -0.35, 0.6]}
goals:
  in_bin: {can: bin1, bottle: bin1, thin_can: bin1}
  clean: {table: table1, after: all}
