# More objects in another arrangement: six objects in two rows, with a partial order
# (both blocks first, the can after block_a, the trays after the can, the mug last).
schema: 1
name: crowded_table
description: Six objects in two rows with a partial order; one bin on the table.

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
    size_m: [0.4, 0.4, 0.2]
    pose: {position_m: [0.0, -0.48, 0.6]}

objects:
  - name: block_a
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.4, -0.2, 0.6]}
    mass_kg: 0.1
  - name: block_b
    shape: {kind: box, size_m: [0.04, 0.06, 0.05]}
    pose: {position_m: [0.4, 0.2, 0.6], quat_xyzw: [0.0, 0.0, 0.3826834, 0.9238795]}
    mass_kg: 0.1
  - name: can
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.1}
    pose: {position_m: [0.42, 0.0, 0.6]}
    mass_kg: 0.12
    after: [block_a]
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.62, -0.12, 0.6]}
    mass_kg: 0.2
    after: [can]
  - name: tray2
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.62, 0.12, 0.6]}
    mass_kg: 0.2
    after: [can, block_b]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.3, 0.35, 0.6]}
    mass_kg: 0.15
    after: [tray1, tray2]

tools:
  sponge:
    pose: {position_m: [0.32, -0.32, 0.6]}

goals:
  in_bin: {block_a: bin1, block_b: bin1, can: bin1, tray1: bin1, tray2: bin1, mug: bin1}
  clean: {table: table1}

expect:
  outcome: success
  plan_length: 18
