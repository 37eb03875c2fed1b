schema: 1
name: tall_bottle_slip
description: A box slips out of the gripper on its way; a tall thin bottle stands next to a box.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.15]
    pose: {position_m: [0.15, -0.5, 0.6]}
objects:
  - name: block
    shape: {kind: box, size_m: [0.05, 0.06, 0.05]}
    pose: {position_m: [0.5, 0.1, 0.6]}
    mass_kg: 0.12
  - name: bottle
    shape: {kind: cylinder, radius_m: 0.022, height_m: 0.2}
    pose: {position_m: [0.55, -0.05, 0.6]}
    mass_kg: 0.15
    after: [block]
tools:
  sponge:
    pose: {position_m: [0.35, 0.35, 0.6]}
goals:
  in_bin: {block: bin1, bottle: bin1}
faults:
  - {kind: slip, object: block, at_fraction: 0.15}
