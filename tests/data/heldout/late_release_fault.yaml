schema: 1
name: late_release_fault
description: The third object's first release lands beside the bin; it must be picked again from the table.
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
  - name: first
    shape: {kind: box, size_m: [0.05, 0.05, 0.05]}
    pose: {position_m: [0.5, -0.2, 0.6]}
    mass_kg: 0.1
  - name: second
    shape: {kind: cylinder, radius_m: 0.03, height_m: 0.08}
    pose: {position_m: [0.6, 0.05, 0.6]}
    mass_kg: 0.1
    after: [first]
  - name: third
    shape: {kind: box, size_m: [0.06, 0.04, 0.05]}
    pose: {position_m: [0.4, 0.15, 0.6]}
    mass_kg: 0.1
    after: [second]
tools:
  sponge:
    pose: {position_m: [0.3, -0.35, 0.6]}
goals:
  in_bin: {first: bin1, second: bin1, third: bin1}
  clean: {table: table1}
faults:
  - {kind: release_offset, object: third, offset_m: [0.3, -0.15, 0.0]}
