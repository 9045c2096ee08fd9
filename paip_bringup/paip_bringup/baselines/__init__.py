"""The two baseline planners of the paper's Fig. 7, drop-in replacements for PaiP's planner.

- ``apf``: the model-based planner (paper ref. [37]): an artificial potential field on the cost
  map, every object an obstacle, no pushing.
- ``bspline`` + ``rollout``: the simulation-based planner (paper ref. [13]): random B-spline
  candidates rolled out in a private PyBullet copy of the scene as the robot perceives it.
- ``baseline_planner_node``: the ROS layer (same topics, action and stats as
  ``interactive_planner``), parameter ``method`` picks one of the two.
"""
