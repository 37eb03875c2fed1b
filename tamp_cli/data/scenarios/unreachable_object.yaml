# Fails on purpose: the block stands at the far corner of the table, 1.07 m from the arm's base,
# beyond the Panda's reach (about 0.85 m). The task plan exists; no grasp has an IK solution, so
# `tamp plan` stops with exit code 1, names the object and what was tried, and still writes report.json.
schema: 1
name: unreachable_object
description: A block beyond the arm's reach; must fail cleanly.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}

table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}

bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}

objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.5, -0.1, 0.6]}
    mass_kg: 0.2
  - name: far_block
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [1.0, -0.45, 0.6]}
    mass_kg: 0.1
    after: [tray1]

tools:
  sponge:
    pose: {position_m: [0.3, -0.35, 0.6]}

goals:
  in_bin: {tray1: bin1, far_block: bin1}

expect:
  outcome: no_plan
  plan_length: 5
  message_contains: "'far_block' is unreachable"
