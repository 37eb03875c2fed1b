schema: 1
name: rolling_cans
description: Cans dropped into a deep bin on the floor; they may roll a while before they rest.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.65]}
table:
  name: table1
  size_m: [1.2, 1.3, 0.05]
  pose: {position_m: [0.45, 0.0, 0.65]}
bins:
  - name: deep_bin
    size_m: [0.36, 0.36, 0.4]
    pose: {position_m: [-0.38, -0.15, 0.0]}
objects:
  - name: can1
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.12}
    pose: {position_m: [0.45, -0.2, 0.65]}
    mass_kg: 0.15
  - name: can2
    shape: {kind: cylinder, radius_m: 0.032, height_m: 0.09}
    pose: {position_m: [0.55, 0.05, 0.65]}
    mass_kg: 0.15
  - name: can3
    shape: {kind: cylinder, radius_m: 0.025, height_m: 0.14}
    pose: {position_m: [0.4, 0.2, 0.65]}
    mass_kg: 0.12
tools:
  sponge:
    pose: {position_m: [0.3, 0.4, 0.65]}
goals:
  in_bin: {can1: deep_bin, can2: deep_bin, can3: deep_bin}
