"""PyBullet cabinet world, e-skin emulation and scenario generator: the simulated arm and world PaiP reaches into."""
