# Test data: the mug stands on tray2 but must come after tray2, so no order exists.
# The loader refuses it as a deadlock (exit 2); built without the load checks, Fast Downward proves the
# task unsolvable.
schema: 1
name: stack_conflict
description: Mug stacked on tray2 but ordered after it.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
  home_joints_rad: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]

table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, -0.05], size_xy_m: [0.24, 0.3]}

bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}

objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.55, -0.15, 0.6]}
    mass_kg: 0.2
  - name: tray2
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.55, 0.07, 0.6]}
    mass_kg: 0.2
    after: [tray1]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.55, 0.07, 0.64]}
    mass_kg: 0.15
    after: [tray2]

tools:
  gripper: l_gripper
  sponge:
    name: sponge
    size_m: [0.08, 0.05, 0.03]
    pose: {position_m: [0.3, -0.35, 0.6]}
    mass_kg: 0.05

goals:
  in_bin: {tray1: bin1, tray2: bin1, mug: bin1}
  clean: {table: table1, after: all}

planning:
  planner: psbirrt
  time_limit_s: 5.0
  seed: 0

expect:
  outcome: no_plan

