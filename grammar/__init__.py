"""The plan language grammar (plan.lark), shipped as package data ``somass.grammar``."""
