"""Experiments that measure behavioural modules the way the thesis did (DESIGN §9)."""
