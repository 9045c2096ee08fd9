"""Whole-graph runner, shared parameters, the paip command, the test harness and the experiments."""
