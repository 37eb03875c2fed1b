# Invalid on purpose: the `after:` constraints form a cycle (tray1 -> tray2 -> mug -> tray1),
# so no order can satisfy them. `tamp validate` and `tamp plan` must reject it with exit code 2.
schema: 1
name: dependency_cycle
description: Cyclic ordering constraints; must be rejected with a clear message.

robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}

table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}

bins:
  - name: bin1
    size_m: [0.3, 0.3, 0.14]
    pose: {position_m: [0.1, 0.5, 0.6]}

objects:
  - name: tray1
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.55, -0.15, 0.6]}
    mass_kg: 0.2
    after: [mug]
  - name: tray2
    shape: {kind: urdf, path: tray/traybox.urdf, scale: 0.3, size_m: [0.182, 0.182, 0.04]}
    pose: {position_m: [0.55, 0.07, 0.6]}
    mass_kg: 0.2
    after: [tray1]
  - name: mug
    shape: {kind: urdf, path: objects/mug.urdf, scale: 0.7, size_m: [0.064, 0.092, 0.076]}
    pose: {position_m: [0.4, 0.2, 0.6]}
    mass_kg: 0.15
    after: [tray2]

tools:
  sponge:
    pose: {position_m: [0.3, -0.35, 0.6]}

goals:
  in_bin: {tray1: bin1, tray2: bin1, mug: bin1}
  clean: {table: table1}

expect:
  outcome: bad_input
  message_contains: "form a cycle (tray1 -> mug -> tray2 -> tray1"
