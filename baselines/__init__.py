"""Planners the paper's planner is compared with, and the planner registry.

Holds: the registry (:mod:`baselines.registry`, a leaf) and the one place built-ins are
registered (:mod:`baselines.builtin`); OMPL's RRT family behind the suite's protocol
(:mod:`baselines.ompl_family`); the simulated range sensor (:mod:`baselines.sensor`);
the reactive machinery (:mod:`baselines.reactive`) and the reactive planners: bug
(hit-and-leave, :mod:`baselines.bug`), HIMM with VFH/VFF (:mod:`baselines.himm`),
Khatib's APF (:mod:`baselines.apf`).

May import: ``potplan`` (its grid utilities, :mod:`potplan.problem`), ``ompl``, numpy,
shapely.  Never imports ``benchmarks``.
"""
