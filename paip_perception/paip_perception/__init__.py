"""Interaction features from touch (recursive least squares theta), memory pool, observed grid."""
