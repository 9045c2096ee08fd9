"""Cartesian impedance control that tracks the plan compliantly under contact-force limits."""
