"""Interaction-feature estimation from touch (recursive least squares theta), the memory pool and the observed grid."""
