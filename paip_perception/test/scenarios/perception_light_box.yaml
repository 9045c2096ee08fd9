# One light movable box straight ahead of the arm's home pose, pushed along +y by the
# perception integration test: theta = [k, c, f] = [100, 40, 4], about 21 N at the end of a
# 15 cm push, under the 35 N force limit the test gives the controller. (With f = 2 N, about
# 0.5 N of model error, the box's inertia in the stop-and-go ramps, was already 25 % of f.)
name: perception_light_box
seed: 0
objects:
  - id: 0
    shape: box
    xy: [0.575, 0.30]
    dims: [0.06, 0.06, 0.16]
    mass_kg: 1.0
    theta: [100.0, 40.0, 4.0]
targets: [[0.575, 0.42, 0.10]]
