"""Small, dependency-free statistics for the report (tested against known values).

Wilson score interval for a proportion; Mann-Whitney U test (two-sided, normal
approximation with tie correction and continuity correction, exact enumeration for small
samples without ties); Fisher's exact test (two-sided, 2x2); Holm's step-down correction.
"""

from __future__ import annotations

import math
from itertools import combinations


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """95% Wilson score interval of a success proportion (0, 0 for n = 0 -> (0, 1)).

    Examples
    --------
    >>> [round(x, 4) for x in wilson(8, 10)]
    [0.4902, 0.9433]
    """
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def _norm_sf(z: float) -> float:
    return 0.5 * math.erfc(z / math.sqrt(2))


def mann_whitney(x, y) -> float:
    """Two-sided p-value of the Mann-Whitney U test (nan if a sample is empty).

    Examples
    --------
    >>> round(mann_whitney([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]), 4)
    0.0079
    """
    x, y = list(x), list(y)
    n1, n2 = len(x), len(y)
    if n1 == 0 or n2 == 0:
        return math.nan
    allv = sorted((v, g) for g, vs in ((0, x), (1, y)) for v in vs)
    ranks = [0.0] * len(allv)
    i = 0
    ties = 0.0
    while i < len(allv):
        j = i
        while j + 1 < len(allv) and allv[j + 1][0] == allv[i][0]:
            j += 1
        r = (i + j) / 2 + 1
        for k in range(i, j + 1):
            ranks[k] = r
        t = j - i + 1
        ties += t ** 3 - t
        i = j + 1
    r1 = sum(r for r, (_, g) in zip(ranks, allv) if g == 0)
    u1 = r1 - n1 * (n1 + 1) / 2
    u = min(u1, n1 * n2 - u1)
    if ties == 0 and n1 * n2 <= 400 and math.comb(n1 + n2, n1) <= 5_000_000:
        return _exact_u(n1, n2, u)
    n = n1 + n2
    sigma = math.sqrt(n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1))))
    if sigma == 0:
        return 1.0
    z = (abs(u1 - n1 * n2 / 2) - 0.5) / sigma
    return min(1.0, 2 * _norm_sf(max(z, 0.0)))


def _exact_u(n1: int, n2: int, u: float) -> float:
    """P(U <= u) * 2 under H0, by counting rank-sum arrangements (no ties)."""
    # number of ways to get each U value: dynamic programming over (n1, n2)
    counts = {(0, 0): {0: 1}}

    def dist(a, b):
        if (a, b) in counts:
            return counts[(a, b)]
        out: dict[int, int] = {}
        if a > 0:
            for k, v in dist(a - 1, b).items():
                out[k + b] = out.get(k + b, 0) + v
        if b > 0:
            for k, v in dist(a, b - 1).items():
                out[k] = out.get(k, 0) + v
        counts[(a, b)] = out
        return out

    d = dist(n1, n2)
    total = sum(d.values())
    below = sum(v for k, v in d.items() if k <= u)
    return min(1.0, 2 * below / total)


def fisher_exact(a: int, b: int, c: int, d: int) -> float:
    """Two-sided p-value of Fisher's exact test for [[a, b], [c, d]].

    Examples
    --------
    >>> round(fisher_exact(5, 0, 0, 5), 4)
    0.0079
    """
    n1, n2, m = a + b, c + d, a + c
    n = n1 + n2

    def prob(k):
        return math.comb(n1, k) * math.comb(n2, m - k) / math.comb(n, m)

    lo, hi = max(0, m - n2), min(n1, m)
    p0 = prob(a)
    return min(1.0, sum(p for k in range(lo, hi + 1) if (p := prob(k)) <= p0 * (1 + 1e-9)))


def holm(pvalues: list[float]) -> list[float]:
    """Holm-adjusted p-values (same order as given; nan stays nan).

    Examples
    --------
    >>> holm([0.01, 0.04, 0.03])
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
