"""The factory of the paper's planner (``potplan.PotentialAStar``) for the registry.

Given a :class:`potplan.problem.Problem`, the planner runs the paper's pipeline on its
static map (``problem.geometry``: Minkowski sum, convex hull or exact pieces, scan-line
fill); without one (a bare OMPL problem) it classifies cells with ``si``'s validity
checker.  The registrations are in :mod:`baselines.builtin`.
"""

from __future__ import annotations

from potplan import PotentialAStar, PotentialAStarConfig


def make_potplan(si, problem, config: PotentialAStarConfig):
    geometry = problem.geometry if problem is not None else None
    return PotentialAStar(si, config, geometry=geometry)


def make_potplan_se2(si, problem, config):
    """Our extension over (x, y, theta) (:class:`potplan.sliced.SlicedPotentialAStar`)."""
    from potplan.sliced import SlicedPotentialAStar

    geometry = problem.geometry if problem is not None else None
    return SlicedPotentialAStar(si, config, geometry=geometry)
