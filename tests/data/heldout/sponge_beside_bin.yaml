schema: 1
name: sponge_beside_bin
description: The sponge waits 9 cm from the bin that receives the last object, so the hand ends above it.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.55, 0.05], size_xy_m: [0.2, 0.24]}
bins:
  - name: bin1
    size_m: [0.26, 0.26, 0.12]
    pose: {position_m: [0.35, -0.45, 0.6]}
objects:
  - name: cube
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.55, 0.3, 0.6]}
    mass_kg: 0.1
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.6, -0.15, 0.6]}
    mass_kg: 0.15
    after: [cube]
tools:
  sponge:
    pose: {position_m: [0.6, -0.4, 0.6]}
goals:
  in_bin: {cube: bin1, mug: bin1}
  clean: {table: table1}
