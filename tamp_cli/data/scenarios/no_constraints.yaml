# The paper's objects with no `after:` constraints at all: the planner chooses the order freely,
# and wiping still needs every object in the bin first (the wipe goal's `after: all`).
schema: 1
name: no_constraints
description: Three objects, no ordering constraints; wipe after all.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}

table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, 0.0], size_xy_m: [0.24, 0.3]}

bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}

objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.45, -0.2, 0.6]}
    mass_kg: 0.2
  - name: tray2
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.62, 0.0, 0.6]}
    mass_kg: 0.2
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.4, 0.22, 0.6]}
    mass_kg: 0.15

tools:
  sponge:
    pose: {position_m: [0.3, -0.4, 0.6]}

goals:
  in_bin: {tray1: bin1, tray2: bin1, mug: bin1}
  clean: {table: table1}

expect:
  outcome: success
  plan_length: 8
