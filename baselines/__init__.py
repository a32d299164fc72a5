"""Baseline planners the paper compares itself with (bug, HIMM/VFH, Khatib APF).

OMPL's own planners (RRT family) are registered by :mod:`benchmarks.registry`.
"""
