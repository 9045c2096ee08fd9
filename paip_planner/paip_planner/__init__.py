"""PaiP interactive planning: motion intention and OMPL RRT-Connect on the cost map.

Also the planner benchmark (E1).
"""
