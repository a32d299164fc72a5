"""``benchmark plan SCENE --planner NAME``: plan once, certify the path, draw it.

OMPL, the planners and matplotlib are imported when the command runs, not when the
parser is built (``benchmark --help`` and bad input answer without loading them).
"""

from __future__ import annotations

import time

from baselines import registry
from potplan.problem import report_of

from ..errors import UsageError
from ._common import (
    load_one,
    load_plugins,
    output_path,
    plugin_argument,
    positive_float,
    read_plugins,
)


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="plan once on a scene and draw the path",
                       description="Plan once on a scene through OMPL's SimpleSetup, print the "
                                   "status, planning time, path length and whether every path "
                                   "segment passes the exact swept collision check, and draw "
                                   "the path. Moving obstacles are frozen at t=0. Exit code 0 "
                                   "when a certified solution was found, 1 otherwise, 2 on bad "
                                   "input.")
    p.add_argument("scene", help="scene file, or FILE.scen#LINE")
    p.add_argument("-p", "--planner", default="rrtconnect",
                   help="registered planner name (default rrtconnect; see the README)")
    p.add_argument("-t", "--time-limit", type=positive_float, default=1.0,
                   help="planning time limit in seconds (default 1)")
    p.add_argument("-s", "--seed", type=int, default=1,
                   help="seed of OMPL's random number generator (default 1)")
    p.add_argument("--motion", choices=("exact", "resolution"), default="exact",
                   help="motion checking: the exact swept check, or OMPL's sampling at a "
                        "resolution finer than the thinnest obstacle, which can clip corners "
                        "(default exact)")
    p.add_argument("-o", "--output", default=None, help="PNG to write (default: no drawing)")
    plugin_argument(p)


def run(args) -> int:
    from ompl import util as ou

    from ..world.ompl_setup import OmplStatus, make_setup, path_states
    from ..world.problem import scene_problem

    ou.RNG.setSeed(args.seed)  # before OMPL creates any generator
    load_plugins(read_plugins(args.plugin))
    spec = registry.get(args.planner)
    if spec.kind is registry.PlannerKind.REPLAY:
        raise UsageError(f"{spec.name} is no planner: it replays a crowd episode's recorded "
                         f"walk; run it with `benchmark run FILE.txt#ID --planners "
                         f"{spec.name}`")
    out = output_path(args.output) if args.output else None
    scene = load_one(args.scene)
    refused = spec.not_applicable(scene.dim, scene.rotates, scene.has_meshes)
    if refused:
        raise UsageError(f"{scene.path or scene.name}: {refused}")
    ss = make_setup(scene, motion=args.motion)
    si = ss.getSpaceInformation()
    planner = spec.make(si, scene_problem(scene, freeze_at=0.0))
    ss.setPlanner(planner)
    ss.setup()  # query-independent set-up (and loading compiled kernels) is not timed
    t0 = time.perf_counter()
    status = OmplStatus.of(ss.solve(args.time_limit))
    elapsed = time.perf_counter() - t0
    exact = ss.haveExactSolutionPath()
    states: list = []
    if ss.haveSolutionPath():
        if spec.simplify and exact:
            ss.simplifySolution()
        states = path_states(ss.getSolutionPath(), scene.space)
    certified = exact and len(states) >= 2 and ss.world.path_valid_at(states, 0.0)
    print(f"scene      {scene.name}  ({scene.path})")
    print(f"planner    {spec.name}  seed {args.seed}  time limit {args.time_limit:g} s  "
          f"motion check {args.motion}")
    print(f"status     {status.value}")
    print(f"time       {elapsed:.4f} s")
    if states:
        length = ss.getSolutionPath().length()
        note = "" if exact else "; approximate: it does not reach the goal, not a solution"
        print(f"length     {length:.4f} m  ({len(states)} states{note})")
        if scene.reference_length:
            ratio = length / scene.reference_length
            print(f"reference  {scene.reference_length:.4f} m  (ratio {ratio:.4f})")
    else:
        print("length     - (no path)")
    report = report_of(planner)
    reason = report.reason if report is not None else ""
    if not exact:
        print(f"reason     {reason or 'the planner gives no reason (it does not report one)'}")
    if exact:
        verdict = "yes: every segment passes the exact swept check" if certified \
            else "NO: a segment collides under the exact swept check"
        print(f"certified  {verdict}")
    if out is not None:
        _draw(out, scene, states, f"{spec.name} ({status.value})")
        print(f"wrote      {out}")
    return 0 if certified else 1


def _draw(out, scene, states, label: str) -> None:
    """The scene and the path (if any) to the PNG ``out``."""
    from ..world.draw import draw_path, draw_scene, new_figure, save_figure

    fig, ax = new_figure(scene)
    draw_scene(ax, scene)
    if states:
        draw_path(ax, states, label=label, scene=scene)
        ax.legend(loc="upper right", fontsize=7)
    save_figure(fig, out)
