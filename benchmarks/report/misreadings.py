"""Claim 3.2 / 6.3.2: "in the edge detection approaches there might be a problem in
accurate readings by the sensors ... a misreading may lead to collision but in this
algorithm no edge detection kind of a thing is done and hence it is free from the
problems faced due to inaccuracies."

Judged on the ``noisy`` set (scenes tagged ``misreads:R``: a sonar misreading a share
R of its beams, no bumper, so a misreading can become a collision; R = 0 is the
faultless control of the same ``layout:``), with the map-based planners perceiving the
moving obstacles through the same sonar (``perception: sonar``).  A collision *caused by
misreadings* is one under misreadings (R > 0) on a layout where none of the same
planner's faultless runs collides (on a layout without a faultless run every collision
counts): in a dynamic scene the moving obstacles alone can make a planner collide, and
the control takes those out.  The rule:

The rule is applied to the paper's method as written and, on a second line, to our
extension (the subject).

- **not supported** if misreadings cause any collision of the subject, or its
  success under misreadings is significantly lower than on the control (Fisher, one
  test);
- **supported** if not, and misreadings cause collisions of every edge-detection
  planner (role ``edge-detection``) significantly more often than of the paper's planner
  (Fisher per planner on runs under misreadings, Holm);
- **mixed** otherwise: the paper's planner is unaffected but the contrast with edge
  detection is not shown (its misreadings do not cause significantly more collisions, or
  the samples are too small).

The measured text states that the paper's planner plans offline on the map in a static
scene and reads no sonar there, so its immunity on static scenes is by construction.
"""

from __future__ import annotations

import math

from potplan.problem import FailureCode

from .stats import holm
from .verdict import (
    ALPHA,
    Judgement,
    fisher_runs,
    fmt,
    insufficient,
    names,
    of,
    opponents_of,
    rate,
    tally,
)

EDGE_DETECTION = "edge-detection"
SECTION = "3.2, 6.3.2"
TEXT = "No edge detection, so no collisions from sensor misreadings."
RULE = ("on `noisy` (a sonar misreading a share R of its beams, no bumper, moving "
        "obstacles perceived through it; R = 0 the control of each layout): a collision "
        "is caused by misreadings if it is under R > 0 on a layout where the planner's "
        "faultless runs do not collide; not supported if misreadings cause a collision "
        "of the subject, or its success under misreadings is significantly lower "
        "than on the control (Fisher); supported if not, and misreadings cause "
        "collisions of every planner of role `edge-detection` significantly more often "
        "(Fisher, Holm); else mixed")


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


def layout_of(r) -> str:
    """The layout a noisy scene shares with its other misread levels (its ``layout:``
    tag; the scene itself when it has none)."""
    for t in r.scene_tags:
        key, _, value = str(t).partition(":")
        if key == "layout":
            return value
    return r.scene


def caused_by_misreadings(runs):
    """``hit(r)`` for one planner's runs: a collision under misreadings on a layout where
    none of its faultless runs collides (module docstring)."""
    fouled = {layout_of(r) for r in runs if misreads_of(r) == 0 and collided(r)}
    return lambda r: misreads_of(r) > 0 and collided(r) and layout_of(r) not in fouled


def split(runs, hit) -> str:
    """``static a/n, dynamic b/m``: how many of ``runs`` ``hit`` holds for, by kind of scene."""
    out = []
    for name, dyn in (("static", False), ("dynamic", True)):
        some = [r for r in runs if r.dynamic == dyn]
        if some:
            out.append(f"{name} {sum(map(hit, some))}/{len(some)}")
    return ", ".join(out) or "no runs"


def misreading_claim(records):
    """(section, text, rule, judge, runs) of the claim, judged on the runs whose scene
    states its misreads (the noisy set)."""
    runs = [r for r in records if misreads_of(r) is not None]
    return SECTION, TEXT, RULE, misreading_rule, runs


def misreading_rule(runs, subject) -> Judgement:
    """The verdict on ``subject`` (a role): see the module docstring.  A collision caused
    by misreadings is a counterexample at any sample size; "supported" needs the
    contrast with edge detection to be significant, else too few runs are
    "insufficient evidence"."""
    paper = of(runs, role=subject)
    edges = opponents_of(runs, EDGE_DETECTION)
    if not paper:
        return Judgement("needs runs of the subject on the noisy set (`benchmark run "
                         "noisy`)", "not tested")
    noisy = [r for r in paper if misreads_of(r) > 0]
    control = [r for r in paper if misreads_of(r) == 0]
    caused = caused_by_misreadings(paper)
    hits = sum(map(caused, noisy))
    p_fall, small = fisher_runs(noisy, control) if noisy and control else (math.nan, "no runs")
    fell = (not small) and p_fall < ALPHA and rate(noisy) < rate(control)
    parts = [f"{names(sorted({r.planner for r in paper}))}: {hits} collisions caused by "
             f"misreadings in {len(noisy)} runs under misreadings ({split(noisy, caused)}; "
             f"{sum(map(collided, noisy))} colliding, {sum(map(collided, control))} of "
             f"{len(control)} faultless); success {tally(noisy)} under misreadings vs "
             f"{tally(control)} faultless"
             + (f" (Fisher p = {fmt(p_fall, 3)})" if not small else f" ({small})")
             + "; it plans on the map in a static scene and reads no sonar there"]
    contrast, decidable = _contrast(runs, noisy, caused, edges, parts)
    if hits or fell:
        return Judgement("; ".join(parts), "not supported")
    if contrast:
        return Judgement("; ".join(parts), "supported")
    if not decidable:
        return Judgement("; ".join(parts), insufficient(len(noisy), _needed(len(edges)),
                                                        "runs under misreadings each"))
    return Judgement("; ".join(parts), "mixed")


def _needed(m: int) -> int:
    """Runs per side with which Fisher's test could reach significance after Holm over
    ``m`` edge-detection planners (the most extreme table)."""
    from .stats import smallest_p

    n = 2
    while smallest_p("fisher", n, n) * max(1, m) > ALPHA and n < 10_000:
        n += 1
    return n


def _contrast(runs, ours, our_hit, edges, parts) -> tuple[bool, bool]:
    """(whether misreadings cause collisions of every edge-detection planner significantly
    more often than of the subject, whether any of those tests could reach significance):
    the subject's runs under misreadings ``ours``, its predicate ``our_hit``; Fisher per
    planner, Holm; the figures go to ``parts``."""
    if not edges:
        parts.append("no planner of role `edge-detection` ran on the noisy set")
        return False, True
    ours_hit = sum(map(our_hit, ours))
    raw = []
    for p in edges:
        mine = of(runs, planner=p)
        hit = caused_by_misreadings(mine)
        theirs = [r for r in mine if misreads_of(r) > 0]
        control = [r for r in mine if misreads_of(r) == 0]
        p_val, small = fisher_runs(theirs, ours, hit=hit, hit_b=our_hit)
        raw.append((p, theirs, control, hit, p_val, small))
    adj = holm([x[4] for x in raw])
    holds = []
    for (p, theirs, control, hit, _, small), ph in zip(raw, adj):
        c_theirs = sum(map(hit, theirs))
        more = (not small) and ph < ALPHA and c_theirs / len(theirs) > ours_hit / len(ours)
        holds.append(more)
        parts.append(f"{p}: {c_theirs} collisions caused by misreadings in {len(theirs)} runs "
                     f"under misreadings ({split(theirs, hit)}; "
                     f"{sum(map(collided, theirs))} colliding, "
                     f"{sum(map(collided, control))} of {len(control)} faultless), "
                     + (f"Holm p = {fmt(ph, 3)}" if not small else f"({small})")
                     + (", more" if more else ", not shown"))
    return all(holds), not all(x[5] for x in raw)
