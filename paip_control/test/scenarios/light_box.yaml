# One light movable box on the second leg of the L path (0.575, 0.08) -> (0.575, 0.30) ->
# (0.46, 0.30): weak spring, little damping and friction (theta = [k, c, f] = [10, 5, 1]),
# so the arm pushes it along -x without coming near the force limit.
name: light_box
seed: 0
objects:
  - id: 0
    shape: box
    xy: [0.50, 0.30]
    dims: [0.06, 0.06, 0.18]
    mass_kg: 0.3
    theta: [10.0, 5.0, 1.0]
targets: [[0.46, 0.30, 0.10]]
