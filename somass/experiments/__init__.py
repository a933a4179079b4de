"""Experiments that measure behavioural modules the way the thesis did (docs/architecture.md §9)."""
