# Two bins with objects assigned to each: the trays go to tray_bin on the left, the mug and the
# block to waste_bin on the right. tray2 after tray1 as in the paper; no wiping in this scene.
schema: 1
name: two_bins
description: Two bins on either side, objects assigned to each; no wipe goal.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}

table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}

bins:
  - name: tray_bin
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}
  - name: waste_bin
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, -0.5, 0.6]}

objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.5, 0.15, 0.6]}
    mass_kg: 0.2
  - name: tray2
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.6, -0.1, 0.6]}
    mass_kg: 0.2
    after: [tray1]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.38, -0.2, 0.6]}
    mass_kg: 0.15
  - name: block
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.35, 0.0, 0.6]}
    mass_kg: 0.1

tools:
  sponge:
    pose: {position_m: [0.3, 0.3, 0.6]}

goals:
  in_bin: {tray1: tray_bin, tray2: tray_bin, mug: waste_bin, block: waste_bin}

expect:
  outcome: success
  plan_length: 9
