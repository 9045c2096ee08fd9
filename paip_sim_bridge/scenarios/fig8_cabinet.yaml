# The household cabinet of the paper's Fig. 8: touch a beverage behind two bottles.
# - water_bottle: water-filled, too heavy to push (friction 30 N >= theta_max 20 N): inoperable,
#   pushing it more than 1 cm is a catastrophic event. The planner must go around it.
# - plastic_bottle: light and movable (operable): the arm can push it aside.
# - beverage: the can to touch; the target is the control-point position with the distal link
#   (radius 0.052 m) touching the can's front face.
# - two boxes at the sides make the cabinet crowded, so that no collision-free path exists.
# Object fields: shape (box|cylinder|bottle|irregular), xy (m, world), yaw (rad),
# dims (box [sx, sy, h]; cylinder/bottle [radius, h]; irregular [h] + vertices), mass_kg,
# theta [k N/m, c N s/m, f N], fixed (bool). Targets: [x, y, z] in world, m.
seed: 0
name: fig8_cabinet
workspace_min_xy: [0.3, 0.05]
workspace_max_xy: [0.85, 0.6]
objects:
- {id: 0, shape: bottle, xy: [0.525, 0.29], yaw: 0.0, dims: [0.04, 0.24], mass_kg: 2.0,
   theta: [300.0, 120.0, 30.0], fixed: false}
- {id: 1, shape: bottle, xy: [0.635, 0.28], yaw: 0.0, dims: [0.035, 0.22], mass_kg: 0.25,
   theta: [40.0, 10.0, 2.0], fixed: false}
- {id: 2, shape: cylinder, xy: [0.575, 0.47], yaw: 0.0, dims: [0.033, 0.15], mass_kg: 0.4,
   theta: [150.0, 30.0, 4.0], fixed: false}
- {id: 3, shape: box, xy: [0.39, 0.36], yaw: 0.3, dims: [0.09, 0.12, 0.2], mass_kg: 1.0,
   theta: [200.0, 60.0, 8.0], fixed: false}
- {id: 4, shape: box, xy: [0.77, 0.38], yaw: -0.2, dims: [0.08, 0.1, 0.18], fixed: true}
targets:
- [0.575, 0.38, 0.1]
