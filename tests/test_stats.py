"""Report statistics: the glue over scipy.stats gives scipy's values (recorded here from
scipy 1.17) and handles the edge cases the report meets."""

import math

import pytest

from benchmarks.report.stats import (
    fisher_exact,
    holm,
    mann_whitney,
    too_small,
    wilcoxon_paired,
    wilson,
)

X = [-0.1, 0.1, 0.6, -1.3, 1.2, 0.4, -0.6, 0.9, -0.3, 1.4, 0.2, -0.8]
Y = [1.1, 0.7, -0.2, 1.9, 0.5, 1.6, 0.3, 2.2, 0.8]


def test_mann_whitney_matches_scipy():
    # scipy.stats.mannwhitneyu(X, Y, alternative="two-sided").pvalue, method "auto": exact
    # for the small tie-free samples, asymptotic (tie-corrected) above 8 per group
    assert mann_whitney([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]) == pytest.approx(0.0079365079)
    assert mann_whitney(X, Y) == pytest.approx(0.04282560923089135)
    assert mann_whitney(X + [0.1], Y) == pytest.approx(0.032557235160037626)  # ties
    assert mann_whitney(X, Y) == pytest.approx(mann_whitney(Y, X))
    assert mann_whitney([1, 1, 1], [1, 1, 1]) == 1.0
    assert math.isnan(mann_whitney([], [1.0]))


def test_fisher_matches_scipy():
    assert fisher_exact(3, 7, 8, 2) == pytest.approx(0.06977851869492736)
    assert fisher_exact(1, 9, 11, 3) == pytest.approx(0.0027594561852200836)
    assert fisher_exact(5, 5, 5, 5) == pytest.approx(1.0)


def test_wilson_and_holm():
    lo, hi = wilson(0, 5)
    assert lo == 0.0 and hi == pytest.approx(0.4345, abs=1e-4)
    assert wilson(5, 5)[1] == 1.0
    assert holm([0.01, 0.04, 0.03, math.nan])[:3] == [0.03, 0.06, 0.06]


def test_wilcoxon_and_the_too_small_rule():
    assert wilcoxon_paired([1, 2, 3, 4, 5, 6], [2, 3, 4, 5, 6, 8]) == pytest.approx(0.03125)
    assert wilcoxon_paired([1, 2], [1, 2]) == 1.0
    assert math.isnan(wilcoxon_paired([], []))
    with pytest.raises(ValueError):
        wilcoxon_paired([1], [1, 2])
    # the smallest p-value each test can give with these sizes decides whether it is run
    assert "0.1" in too_small("mann-whitney", 3, 3) and too_small("mann-whitney", 4, 4) is None
    assert too_small("wilcoxon", 4) and too_small("wilcoxon", 6) is None
    assert too_small("fisher", 2, 2) and too_small("fisher", 4, 4) is None
