"""The potplan benchmark harness: scenes, collision world, OMPL problems, CLI.

Imports point downward only: this package uses :mod:`potplan` and :mod:`baselines`;
neither of them imports it.
"""

__version__ = "0.1.0"
