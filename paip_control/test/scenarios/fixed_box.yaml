# One fixed box on the second leg of the L path: the arm must press on it without ever
# exceeding the controller's contact-force limit.
name: fixed_box
seed: 0
objects:
  - id: 0
    shape: box
    xy: [0.50, 0.30]
    dims: [0.06, 0.06, 0.18]
    fixed: true
targets: [[0.46, 0.30, 0.10]]
