schema: 1
name: eight_objects
description: Eight objects of four kinds, a mug standing in a tray, two bins and an after chain.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.5, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, 0.0], size_xy_m: [0.2, 0.25]}
bins:
  - name: big_bin
    size_m: [0.42, 0.42, 0.2]
    pose: {position_m: [0.05, 0.5, 0.6]}
  - name: small_bin
    size_m: [0.3, 0.3, 0.15]
    pose: {position_m: [0.1, -0.55, 0.6]}
objects:
  - name: tray_a
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.55, 0.25, 0.6]}
    mass_kg: 0.2
  - name: mug_in_tray
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.6, size_m: [0.053, 0.077, 0.064]}
    pose: {position_m: [0.55, 0.25, 0.608]}
    mass_kg: 0.1
    rests_on: tray_a
  - name: can
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.1}
    pose: {position_m: [0.35, -0.2, 0.6]}
    mass_kg: 0.12
  - name: cube
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.65, -0.05, 0.6]}
    mass_kg: 0.1
  - name: stick
    shape: {kind: box, size_m: [0.03, 0.12, 0.04]}
    pose: {position_m: [0.45, 0.02, 0.6]}
    mass_kg: 0.06
    after: [cube]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.55, -0.3, 0.6]}
    mass_kg: 0.15
    after: [stick]
  - name: small_can
    shape: {kind: cylinder, radius_m: 0.022, height_m: 0.08}
    pose: {position_m: [0.3, 0.25, 0.6]}
    mass_kg: 0.06
  - name: tray_b
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.25, size_m: [0.151, 0.151, 0.035]}
    pose: {position_m: [0.72, -0.18, 0.6]}
    mass_kg: 0.15
    after: [tray_a]
tools:
  sponge:
    pose: {position_m: [0.3, -0.42, 0.6]}
goals:
  in_bin: {tray_a: big_bin, mug_in_tray: big_bin, can: small_bin, cube: small_bin, stick: small_bin, mug: big_bin, small_can: small_bin, tray_b: big_bin}
  clean: {table: table1, after: all}
