"""The built-in planners, registered in this one place (gymnasium's ``envs/__init__``).

:mod:`baselines.registry` imports this module by name on its first lookup and calls
:func:`register_builtins`; nothing else registers built-ins, and importing the module
alone registers nothing (so a tool that imports every module, such as pytest's doctest
collection, cannot register them under another source).

Tags name the roles the report's claim rules use:

- ``paper``: the paper's method as written (Gupta & Jaiswal 2013, ``potplan-paper``):
  what every claim about "this algorithm" judges;
- ``ours``: our extension of it (``potplan``: exact potentials, a space-time local map
  over predicted motion), judged beside the paper's method on each claim's second line;
- ``paper-variant``: ``potplan`` with one of its options changed;
- ``hit-and-leave``: the hit-and-leave family (paper 6.1.4, [8]); ``paper-hit-and-leave``
  the variant the paper describes (leave point within sensor range);
- ``certainty-grid``: histogram / certainty-grid planners (HIMM, paper 6.1.3, [9]);
- ``edge-detection``: the edge-detection family (paper 2, 3.2, [6, 7]);
- ``wall-following``: the wall-following family (paper 2, [3-5]);
- ``genetic``: evolved controllers (paper 6.1.2, [11, 12]), whose config names the
  scenes they were trained on (``training_scenes``; the report splits their results);
- ``potential-field``: Khatib-style artificial potential fields;
- ``sampling``: OMPL's sampling-based planners; ``anytime`` those that refine their path
  until the time limit (they use the whole limit by design, so it never binds them);
- ``traditional``: what claim 7 ("faster than the traditional algorithms") compares with.
"""

from __future__ import annotations

from potplan import PotentialAStarConfig

from .apf import ApfConfig
from .bug import BugConfig
from .dwa import DwaConfig
from .edge import EdgeConfig
from .ga import GaConfig
from .himm import HimmConfig
from .ompl_family import FAMILY, OmplPlannerConfig
from .registry import PlannerKind, alias, register

GRID, SAMPLING, REACTIVE = PlannerKind.GRID, PlannerKind.SAMPLING, PlannerKind.REACTIVE
LOCAL = PlannerKind.LOCAL
_TRADITIONAL = {"rrt", "rrtconnect", "prm"}
#: planners that improve their solution until the time limit: they use all of it by design
_ANYTIME = {"rrtstar", "bitstar"}

LOCAL_MINIMA = ("a potential field stalls where attraction and repulsion cancel, e.g. in "
                "front of a wall straight across the line to the goal (basic/wall)")


_POTPLAN = "baselines.potplan_entry:make_potplan"
_R = "baselines.reactive_entry:"


def register_builtins() -> None:
    """Register every built-in planner (called by the registry on its first lookup;
    importing this module registers nothing)."""
    for name, make, det, desc in FAMILY:
        anytime = {"anytime"} if name in _ANYTIME else set()
        tags = {"sampling"} | anytime | ({"traditional"} if name in _TRADITIONAL else set())
        register(name, make, OmplPlannerConfig(), desc, kind=SAMPLING, tags=tags,
                 deterministic=det)
        register(f"{name}+simplify", make, OmplPlannerConfig(),
                 desc + ", then OMPL's path simplifier", kind=SAMPLING,
                 tags={"sampling"} | anytime,
                 simplify=True, deterministic=det)
    _register_potplan()
    _register_reactive_and_local()


def _register_potplan() -> None:
    """The paper's planner and its variants (each a config of one factory)."""
    register("potplan-paper", _POTPLAN,
             PotentialAStarConfig(prediction_horizon_s=0.0, potentials="wavefront",
                                  direct=False),
             "Gupta & Jaiswal 2013 as written (6.2): grown obstacles, convex hulls, scan-line "
             "fill, the move-count wavefront, A*, and the sub-goal local map of 6.2.3 on the "
             "current snapshot of the moving obstacles", kind=GRID, tags={"paper"})
    alias("potplan-local-paper", "potplan-paper")  # its name until 0.1 (stored results)
    register("potplan", _POTPLAN, PotentialAStarConfig(),
             "potplan, our defaults: the paper's global map with exact potentials (not the "
             "move count) and a space-time local map over predicted motion (ours)",
             kind=GRID, tags={"ours"})
    register("potplan-swept", _POTPLAN, PotentialAStarConfig(local_search="swept"),
             "potplan whose local map occupies each moving obstacle's swept region over the "
             "prediction horizon and plans around it with the paper's local A* (ours)",
             kind=GRID, tags={"paper-variant"})
    register("potplan-exact", _POTPLAN, PotentialAStarConfig(hull="exact"),
             "potplan with the exact Minkowski sum instead of the convex hull", kind=GRID,
             tags={"paper-variant"})
    register("potplan-descent", _POTPLAN,
             PotentialAStarConfig(mode="descent", potentials="wavefront"),
             "potplan moving by the paper's descent rule (lower potential, F_P/F_S repulsion)",
             kind=GRID, tags={"paper-variant"})
    register("potplan+smooth", _POTPLAN, PotentialAStarConfig(hull="exact", smooth=True),
             "potplan (exact sum) with certified any-angle shortcutting", kind=GRID,
             tags={"paper-variant"})
    from potplan.sliced import SlicedConfig

    register("potplan-se2", "baselines.potplan_entry:make_potplan_se2", SlicedConfig(),
             "potplan for a rotating robot in the plane (ours): the paper's growth, hull, "
             "fill and search on K orientation slices of (x, y, theta), C-space slicing "
             "(Lozano-Perez 1983)", kind=GRID, tags={"ours-rotating"}, dims=(2,),
             rotating=(2,), translating=False)


def _register_reactive_and_local() -> None:
    """The paper's comparison planners that drive with a sensor, and DWA."""
    register("bug2", _R + "make_bug2", BugConfig(variant="bug2"),
             "Bug2 (Lumelsky & Stepanov 1987): m-line hit-and-leave", kind=REACTIVE,
             tags={"hit-and-leave", "traditional"}, dims=(2,))
    register("bug1", _R + "make_bug1", BugConfig(variant="bug1"),
             "Bug1 (Lumelsky & Stepanov 1987): circumnavigate, leave at the closest point",
             kind=REACTIVE, tags={"hit-and-leave", "traditional"}, dims=(2,))
    register("bug-sensor", _R + "make_bug_sensor", BugConfig(variant="sensor"),
             "the paper's hit-and-leave (6.1.4): random turn, leave point within sensor range",
             kind=REACTIVE, tags={"hit-and-leave", "paper-hit-and-leave"}, dims=(2,),
             limitation="the paper's variant only leaves within sensor range of the hit point; "
                        "after a random turn toward a side joined to the workspace boundary the "
                        "far side is out of reach")
    register("wall-follow", _R + "make_wall_follow", BugConfig(variant="wall"),
             "wall following (the paper's [3-5] as its Section 2 describes them): to the "
             "nearest wall, follow it until the course to the goal is free", kind=REACTIVE,
             tags={"wall-following", "traditional"}, dims=(2,))
    register("edge-detect", _R + "make_edge_detect", EdgeConfig(),
             "edge detection (Borenstein & Koren 1988): stop, scan, pass the nearer edge of "
             "the obstacle ahead", kind=REACTIVE, tags={"edge-detection", "traditional"},
             dims=(2,))
    register("ga", _R + "make_ga", GaConfig(),
             "genetic-algorithm step controller (paper 6.1.2; Goldberg 1989): an evolved "
             "attitude per sonar feedback", kind=REACTIVE, tags={"genetic", "traditional"},
             dims=(2,),
             limitation="an evolved reactive controller (shipped chromosome: fitness 1.03 of "
                        "1.5 on its four training scenes): it stalls in front of a long wall "
                        "straight across the way to the goal",
             expected_failures=("basic/triangle-robot.yaml", "basic/wall.yaml"))
    register("himm", _R + "make_himm_vfh", HimmConfig(steering="vfh"),
             "HIMM histogram grid + VFH steering (Borenstein & Koren 1991)", kind=REACTIVE,
             tags={"certainty-grid", "traditional"}, dims=(2,),
             limitation="VFH is a local method: it can steer into a dead end (basic/l-robot, "
                        "where the wall it follows meets the workspace boundary)",
             expected_failures=("basic/l-robot.yaml",))
    register("himm-vff", _R + "make_himm_vff", HimmConfig(steering="vff"),
             "HIMM histogram grid + VFF forces (Borenstein & Koren 1989)", kind=REACTIVE,
             tags={"certainty-grid"}, dims=(2,),
             limitation="VFF " + LOCAL_MINIMA + "; basic/triangle-robot too, where the obstacle "
                        "field in front of the goal traps it",
             expected_failures=("basic/triangle-robot.yaml", "basic/wall.yaml"))
    register("apf", _R + "make_apf", ApfConfig(),
             "Khatib (1986) artificial potential field on sensed obstacles", kind=REACTIVE,
             tags={"potential-field", "traditional"}, dims=(2,),
             limitation="APF: " + LOCAL_MINIMA + "; on basic it stalls in front of every obstacle "
                        "that lies across the straight line to the goal",
             expected_failures=("basic/boxes.yaml", "basic/diagonal.yaml", "basic/l-robot.yaml",
                                "basic/triangle-robot.yaml", "basic/wall.yaml"))
    register("dwa", "baselines.dwa:make_dwa", DwaConfig(),
             "Dynamic Window Approach (Fox, Burgard & Thrun 1997), holonomic, following a "
             "global grid plan of the static map as navigation stacks run it",
             kind=LOCAL, tags={"local-planner"}, dims=(2,))
    register("human", "baselines.human:make_human", None,
             "the pedestrian a crowd episode's robot replaces, as recorded (not a planner)",
             kind=PlannerKind.REPLAY, tags={"human"}, dims=(2,),
             limitation="not a planner: it replays a crowd episode's recorded walk and runs "
                        "only on scenes that have one")
