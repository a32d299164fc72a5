"""What a claim rule returns (:class:`Claim`) and how the report prints a number
(:func:`fmt`), shared by the claim modules."""

from __future__ import annotations

import math
from dataclasses import dataclass


def fmt(x, digits=3, pct=False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if pct:
        return f"{100 * x:.0f}%"
    return f"{x:.{digits}f}"


@dataclass
class Claim:
    section: str
    text: str
    test: str
    figures: str
    verdict: str
