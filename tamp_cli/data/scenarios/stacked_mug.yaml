# The mug stands in tray1, on its floor (`rests_on: tray1`). Stacking is visible in the scenario's geometry, so the run knows from the
# start that tray1 is blocked(tray1, mug) until the mug is gone, and the first plan already takes
# the mug first. (Should execution stack one object on another, the pick's geometric check finds it
# and the run replans.) tray2 still comes after tray1, as in the paper.
schema: 1
name: stacked_mug
description: A mug stacked on tray1; the order comes from the stacking.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}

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
    pose: {position_m: [0.55, -0.15, 0.607]}
    mass_kg: 0.15
    rests_on: tray1

tools:
  sponge:
    pose: {position_m: [0.3, -0.35, 0.6]}

goals:
  in_bin: {tray1: bin1, tray2: bin1, mug: bin1}
  clean: {table: table1}

expect:
  outcome: success
  plan_length: 9
  replans: 0
