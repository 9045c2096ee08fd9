# One light movable box straight ahead of the arm's home pose, pushed along +y by the
# perception integration test: theta = [k, c, f] = [60, 40, 2], about 13 N at the end of a
# 15 cm push, well under the 35 N force limit the test gives the controller.
name: perception_light_box
seed: 0
objects:
  - id: 0
    shape: box
    xy: [0.575, 0.30]
    dims: [0.06, 0.06, 0.16]
    mass_kg: 1.0
    theta: [60.0, 40.0, 2.0]
targets: [[0.575, 0.42, 0.10]]
