"""Specific exception types of the suite.

Every user-facing error carries enough to print one line that names the file, the
field and the problem, e.g. ``scenes/x.yaml: obstacles[3].polygon: self-intersecting``.
The CLI prints those lines and exits with code 2; no traceback reaches a user for bad
input.
"""

from __future__ import annotations

from dataclasses import dataclass

from potplan.errors import PotplanError

__all__ = ["FieldProblem", "PotplanError", "SceneError", "SweepInterrupted",
           "UnknownNameError", "UsageError"]


@dataclass(frozen=True)
class FieldProblem:
    """One problem found in one input file."""

    path: str
    field: str
    message: str

    def __str__(self) -> str:
        where = f"{self.path}: {self.field}" if self.field else self.path
        return f"{where}: {self.message}"


class SceneError(PotplanError):
    """A scene file (or a MovingAI file it uses) is malformed.

    ``problems`` lists every problem found in the file, in file order; ``str()`` is the
    first one, so a one-line report is always possible.
    """

    def __init__(self, problems: list[FieldProblem] | FieldProblem):
        if isinstance(problems, FieldProblem):
            problems = [problems]
        if not problems:
            raise ValueError("SceneError needs at least one problem")
        self.problems = list(problems)
        super().__init__(str(self.problems[0]))

    @property
    def path(self) -> str:
        return self.problems[0].path

    @property
    def field(self) -> str:
        return self.problems[0].field


class UnknownNameError(PotplanError):
    """A planner, scene or scene-set name that is not registered (with a suggestion)."""


class UsageError(PotplanError):
    """A command-line value that cannot be used (bad option value, unwritable path)."""


class SweepInterrupted(PotplanError):
    """A sweep stopped by something outside its runs (its Dask scheduler lost): what was
    stored is kept, and rerunning the command resumes.  The CLI prints the one line and
    exits with code 1 (no result), not 2 (the input was fine)."""
