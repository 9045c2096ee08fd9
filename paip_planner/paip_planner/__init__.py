"""Motion intention and OMPL RRT-Connect interactive planning on the operational cost map, with the planner benchmark."""
