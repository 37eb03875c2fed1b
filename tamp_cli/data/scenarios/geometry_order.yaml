# Order from geometry: no `after:` lists at all. The mug stands against the long side of the board,
# a narrow serving board (30 x 6 cm) that the gripper can only take across its width. Fast Downward's
# first plan takes the board first (nothing says otherwise); the motion layer finds the mug in the
# fingers' way, the run adds blocked(board, mug) and the next plan takes the mug first.
schema: 1
name: geometry_order
description: No after lists; the order is found from the geometry (the mug blocks the board).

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
    size_m: [0.36, 0.36, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}

objects:
  - name: board
    shape: {kind: box, size_m: [0.3, 0.06, 0.025]}
    pose: {position_m: [0.5, 0.05, 0.6]}
    mass_kg: 0.2
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.5, -0.18, 0.6]}
    mass_kg: 0.2
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.5, 0.115, 0.6], quat_xyzw: [0.0, 0.0, 0.7071068, 0.7071068]}
    mass_kg: 0.15

tools:
  sponge:
    pose: {position_m: [0.3, -0.4, 0.6]}

goals:
  in_bin: {tray1: bin1, board: bin1, mug: bin1}
  clean: {table: table1}

expect:
  outcome: success
  plan_length: 8
  replans: 1
