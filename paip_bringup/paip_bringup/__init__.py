"""Whole-graph runner, shared node helpers, the paip command, test harness, experiments."""
