"""PyBullet cabinet world, e-skin emulation and scenario generator.

The simulated arm and world PaiP reaches into.
"""
