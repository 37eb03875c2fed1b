schema: 1
name: turned_sponge
description: The sponge lies turned by 45 degrees; the wipe area is 30 cm square.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, 0.0], size_xy_m: [0.3, 0.3]}
bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}
objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.5, 0.0, 0.6]}
    mass_kg: 0.2
tools:
  sponge:
    size_m: [0.09, 0.05, 0.03]
    pose: {position_m: [0.3, -0.35, 0.6], quat_xyzw: [0.0, 0.0, 0.3826834, 0.9238795]}
goals:
  in_bin: {tray1: bin1}
  clean: {table: table1}
