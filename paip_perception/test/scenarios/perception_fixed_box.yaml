# The same box, fixed to the shelf: the arm presses on it until the estimator proves it
# inoperable (force above the capability bound) and the controller backs off.
name: perception_fixed_box
seed: 0
objects:
  - id: 0
    shape: box
    xy: [0.575, 0.30]
    dims: [0.06, 0.06, 0.16]
    fixed: true
targets: [[0.575, 0.42, 0.10]]
