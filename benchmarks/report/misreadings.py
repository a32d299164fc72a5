"""Claim 3.2 / 6.3.2: "in the edge detection approaches there might be a problem in
accurate readings by the sensors ... a misreading may lead to collision but in this
algorithm no edge detection kind of a thing is done and hence it is free from the
problems faced due to inaccuracies."

Judged on the ``noisy`` set (scenes tagged ``misreads:R``: a sonar misreading a share
R of its beams, no bumper, so a misreading can become a collision; R = 0 is the
faultless control), by this rule:

- **not supported** if the paper's planner collides on any noisy run, or its success
  under misreadings (R > 0) is significantly lower than on the control (Fisher, one
  test);
- **supported** if it never collides, its success does not fall significantly, and
  every edge-detection planner (role ``edge-detection``) collides significantly more
  often than it under misreadings (Fisher per planner, Holm);
- **mixed** otherwise: the paper's planner is unaffected but the contrast with edge
  detection is not shown (edge detection does not collide significantly more, or the
  samples are too small).

The measured text states that the paper's planner plans offline on the map in a static
scene and reads no sonar there, so its immunity on static scenes is by construction.
"""

from __future__ import annotations

import math

from potplan.problem import FailureCode

from .stats import holm
from .verdict import ALPHA, PAPER, Claim, fisher_runs, fmt, of, planners_with, rate, tally

EDGE_DETECTION = "edge-detection"
SECTION = "3.2, 6.3.2"
TEXT = "No edge detection, so no collisions from sensor misreadings."
RULE = ("on `noisy` (a sonar misreading a share R of its beams, no bumper; R = 0 the "
        "control): not supported if the paper's planner collides, or its success under "
        "misreadings is significantly lower than on the control (Fisher); supported if "
        "not, and every planner of role `edge-detection` collides significantly more "
        "often under misreadings (Fisher, Holm); else mixed")


def misreads_of(r) -> float | None:
    """The share of misread beams of a run's scene (its scene's ``misreads:R`` tag, which
    the record carries in ``scene_tags``), None for a scene without one."""
    for t in r.scene_tags:
        key, _, value = str(t).partition(":")
        if key == "misreads":
            try:
                return float(value)
            except ValueError:
                return None
    return None


def collided(r) -> bool:
    """A run that ended in a collision (a static drive into an unseen obstacle, or a
    dynamic run with colliding steps)."""
    return r.reason_code == FailureCode.COLLISION.value or r.collisions > 0


def misreading_claim(records) -> Claim:
    """The verdict on the runs whose scene states its misreads (the noisy set)."""
    runs = [r for r in records if misreads_of(r) is not None]
    paper = of(runs, role=PAPER)
    edges = planners_with(runs, EDGE_DETECTION)
    if not paper:
        return Claim(SECTION, TEXT, RULE, "needs runs of the paper's planner on the noisy "
                     "set (`benchmark run noisy`)", "not tested")
    noisy = [r for r in paper if misreads_of(r) > 0]
    control = [r for r in paper if misreads_of(r) == 0]
    hits = sum(collided(r) for r in paper)
    p_fall, small = fisher_runs(noisy, control) if noisy and control else (math.nan, "no runs")
    fell = (not small) and p_fall < ALPHA and rate(noisy) < rate(control)
    parts = [f"paper's planner: {hits} colliding of {len(paper)} runs; success "
             f"{tally(noisy)} under misreadings vs {tally(control)} faultless"
             + (f" (Fisher p = {fmt(p_fall, 3)})" if not small else f" ({small})")
             + "; it plans on the map in a static scene and reads no sonar there"]
    if hits or fell:
        return Claim(SECTION, TEXT, RULE, "; ".join(parts), "not supported")
    contrast = _contrast(runs, noisy, edges, parts)
    return Claim(SECTION, TEXT, RULE, "; ".join(parts), "supported" if contrast else "mixed")


def _contrast(runs, ours, edges, parts) -> bool:
    """Whether every edge-detection planner collides significantly more often under
    misreadings than the paper's planner (its runs under misreadings: ``ours``; Fisher
    per planner, Holm); the figures go to ``parts``."""
    if not edges:
        parts.append("no planner of role `edge-detection` ran on the noisy set")
        return False
    raw = []
    for p in edges:
        theirs = [r for r in of(runs, planner=p) if misreads_of(r) > 0]
        control = [r for r in of(runs, planner=p) if misreads_of(r) == 0]
        p_val, small = fisher_runs(theirs, ours, hit=collided)
        raw.append((p, theirs, control, p_val, small))
    adj = holm([x[3] for x in raw])
    holds = []
    for (p, theirs, control, _, small), ph in zip(raw, adj):
        c_theirs = sum(collided(r) for r in theirs)
        more = (not small) and ph < ALPHA  # ours never collide here: theirs do, more
        holds.append(more)
        parts.append(f"{p}: {c_theirs} colliding of {len(theirs)} runs under misreadings, "
                     f"{sum(collided(r) for r in control)} of {len(control)} faultless, "
                     + (f"Holm p = {fmt(ph, 3)}" if not small else f"({small})")
                     + (", collides more" if more else ", not shown"))
    return all(holds)

