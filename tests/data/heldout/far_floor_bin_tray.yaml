schema: 1
name: far_floor_bin_tray
description: A tray near the edge of reach, to be released into a bin on the floor behind the robot.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.7]}
table:
  name: table1
  size_m: [1.2, 1.3, 0.05]
  pose: {position_m: [0.45, 0.0, 0.7]}
bins:
  - name: floor_bin
    size_m: [0.34, 0.34, 0.45]
    pose: {position_m: [-0.38, 0.0, 0.0]}
objects:
  - name: tray
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.62, 0.2, 0.7], quat_xyzw: [0.0, 0.0, 0.258819, 0.9659258]}
    mass_kg: 0.2
  - name: box
    shape: {kind: box, size_m: [0.04, 0.1, 0.05]}
    pose: {position_m: [0.55, -0.25, 0.7], quat_xyzw: [0.0, 0.0, 0.5, 0.8660254]}
    mass_kg: 0.1
tools:
  sponge:
    pose: {position_m: [0.3, 0.4, 0.7]}
goals:
  in_bin: {tray: floor_bin, box: floor_bin}
