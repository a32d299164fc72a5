"""Statistics for the report: glue over ``scipy.stats`` (the field's library).

Paired data get paired tests: McNemar's exact test on success and Wilcoxon's signed-rank
test on times where two planners ran the same scenes (runs paired by scene and run
index); Fisher and Mann-Whitney only where runs are not paired.

Wilson score interval for a proportion (``binomtest(...).proportion_ci``), the
Mann-Whitney U test (``mannwhitneyu``, two-sided, scipy's exact method for small samples
without ties, else the normal approximation with tie correction), Wilcoxon's signed-rank
test for paired samples (``wilcoxon``), Fisher's exact test (``fisher_exact``), and
Holm's step-down correction on top (scipy has Benjamini-Hochberg, not Holm).

A test whose samples are too small to ever reach the significance level is not run:
:func:`too_small` says why, and the report prints that sentence instead of a p-value.
"""

from __future__ import annotations

import functools
import math
from itertools import combinations

ALPHA = 0.05


def wilson(successes: int, n: int) -> tuple[float, float]:
    """95% Wilson score interval of a success proportion ((0, 1) for n = 0).

    Examples
    --------
    >>> [round(x, 4) for x in wilson(8, 10)]
    [0.4902, 0.9433]
    """
    if n == 0:
        return 0.0, 1.0
    from scipy import stats  # imported on use: every CLI command imports this module

    ci = stats.binomtest(int(successes), int(n)).proportion_ci(method="wilson")
    return float(ci.low), float(ci.high)


def mann_whitney(x, y) -> float:
    """Two-sided p-value of the Mann-Whitney U test (nan if a sample is empty).

    Examples
    --------
    >>> round(mann_whitney([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]), 4)
    0.0079
    """
    x, y = list(x), list(y)
    if not x or not y:
        return math.nan
    if len(set(x) | set(y)) == 1:
        return 1.0  # every value equal: no evidence of a difference
    from scipy import stats

    return float(stats.mannwhitneyu(x, y, alternative="two-sided").pvalue)


def wilcoxon_paired(x, y) -> float:
    """Two-sided p-value of Wilcoxon's signed-rank test on paired samples (1.0 when every
    pair is equal, nan for no pairs).

    Examples
    --------
    >>> round(wilcoxon_paired([1, 2, 3, 4, 5, 6], [2, 3, 4, 5, 6, 8]), 4)
    0.0312
    """
    x, y = list(x), list(y)
    if len(x) != len(y):
        raise ValueError("paired samples must have the same length")
    if not x:
        return math.nan
    if all(a == b for a, b in zip(x, y)):
        return 1.0
    from scipy import stats

    return float(stats.wilcoxon(x, y, alternative="two-sided").pvalue)


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided p-value of McNemar's exact test on paired successes: ``b`` pairs where
    only the first succeeded, ``c`` where only the second did (the binomial test of b
    of b + c at 1/2; 1.0 with no discordant pair).

    Examples
    --------
    >>> round(mcnemar_exact(7, 0), 4)
    0.0156
    >>> mcnemar_exact(3, 3)
    1.0
    """
    if b + c == 0:
        return 1.0
    from scipy import stats

    return float(stats.binomtest(int(b), int(b + c), 0.5).pvalue)


def sign_test(above: int, below: int) -> float:
    """Two-sided p-value of the sign test: ``above`` of ``above + below`` observations
    on one side of a value (ties dropped); the same binomial test as McNemar's.

    Examples
    --------
    >>> round(sign_test(6, 0), 4)
    0.0312
    """
    return mcnemar_exact(above, below)


def pairs_needed(m: int = 1, alpha: float = ALPHA) -> int:
    """The fewest pairs with which a two-sided sign, McNemar or Wilcoxon test can reach
    ``alpha`` after Holm over ``m`` tests (its smallest p-value is 2 / 2**n).

    Examples
    --------
    >>> pairs_needed(1), pairs_needed(5)
    (6, 8)
    """
    n = 1
    while 2 / 2 ** n * max(1, m) > alpha:
        n += 1
    return n


def fisher_exact(a: int, b: int, c: int, d: int) -> float:
    """Two-sided p-value of Fisher's exact test for [[a, b], [c, d]].

    Examples
    --------
    >>> round(fisher_exact(5, 0, 0, 5), 4)
    0.0079
    """
    from scipy import stats

    return float(stats.fisher_exact([[a, b], [c, d]], alternative="two-sided").pvalue)


def smallest_p(test: str, n1: int, n2: int = 0) -> float:
    """The smallest p-value ``test`` ("mann-whitney", "wilcoxon", "fisher") can give
    with these sample sizes (two-sided), whatever the data.

    Examples
    --------
    >>> smallest_p("mann-whitney", 3, 3)
    0.1
    >>> smallest_p("wilcoxon", 5)
    0.0625
    """
    if test == "mann-whitney":
        return 2 / math.comb(n1 + n2, n1) if n1 and n2 else 1.0
    if test in ("wilcoxon", "mcnemar", "sign"):
        return 2 / 2 ** n1 if n1 else 1.0
    if test == "fisher":
        return _fisher_best(n1, n2)
    raise ValueError(f"unknown test {test!r}")


_NAMES = {"mann-whitney": "Mann-Whitney", "wilcoxon": "Wilcoxon", "fisher": "Fisher",
          "mcnemar": "McNemar", "sign": "the sign test"}


def too_small(test: str, n1: int, n2: int = 0, alpha: float = ALPHA) -> str | None:
    """Why ``test`` ("mann-whitney", "wilcoxon", "fisher") cannot reach ``alpha`` with
    these sample sizes (its smallest possible p-value is larger), else None.

    Examples
    --------
    >>> too_small("mann-whitney", 3, 3)
    'n = 3 and 3: the smallest p-value Mann-Whitney can give is 0.1, above 0.05'
    >>> too_small("mann-whitney", 5, 5) is None
    True
    """
    best = smallest_p(test, n1, n2)
    if best <= alpha:
        return None
    sizes = f"{n1} pairs" if test in ("wilcoxon", "mcnemar", "sign") else f"n = {n1} and {n2}"
    return f"{sizes}: the smallest p-value {_NAMES[test]} can give is {best:.3g}, above {alpha:g}"


@functools.lru_cache(maxsize=4096)
def _fisher_best(n1: int, n2: int) -> float:
    """Fisher's smallest p-value with these group sizes: the most extreme 2x2 table (all
    successes on one side)."""
    return fisher_exact(n1, 0, 0, n2) if n1 and n2 else 1.0


def holm(pvalues: list[float]) -> list[float]:
    """Holm-adjusted p-values (same order as given; nan stays nan).

    Examples
    --------
    >>> [round(p, 6) for p in holm([0.01, 0.04, 0.03])]
    [0.03, 0.06, 0.06]
    """
    idx = [i for i, p in enumerate(pvalues) if not math.isnan(p)]
    order = sorted(idx, key=lambda i: pvalues[i])
    m = len(order)
    out = list(pvalues)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        out[i] = running
    return out


def pairs(items):
    return list(combinations(items, 2))
