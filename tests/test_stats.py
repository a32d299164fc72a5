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


# -- each rule of the statistics held by a test (mutation testing, issue 30) ---------------
def test_wilson_at_the_edges():
    from benchmarks.report.stats import wilson

    assert wilson(0, 0) == (0.0, 1.0)  # no runs: nothing known
    lo, hi = wilson(1, 1)
    assert 0.2 < lo < 0.21 and hi == pytest.approx(1.0)


def test_mann_whitney_returns_one_only_when_every_value_is_equal():
    from scipy import stats as st

    from benchmarks.report.stats import mann_whitney

    assert mann_whitney([1, 1], [1, 1]) == 1.0
    x, y = [1, 1, 1, 1], [2, 2, 2, 2]  # two distinct values: a real test
    assert mann_whitney(x, y) == pytest.approx(st.mannwhitneyu(x, y).pvalue)
    assert mann_whitney(x, y) < 0.05


def test_wilcoxon_pairs_its_samples():
    from scipy import stats as st

    from benchmarks.report.stats import wilcoxon_paired

    x, y = [5, 3, 8, 1, 9, 2, 7, 6], [4, 6, 2, 3, 5, 8, 1, 0]
    assert wilcoxon_paired(x, y) == pytest.approx(st.wilcoxon(x, y).pvalue)
    assert wilcoxon_paired(x, y) != pytest.approx(st.wilcoxon(x).pvalue)
    with pytest.raises(ValueError, match="same length"):
        wilcoxon_paired([1, 2], [1])


def test_mcnemar_with_no_discordant_pair_is_one():
    from scipy import stats as st

    from benchmarks.report.stats import mcnemar_exact

    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(9, 2) == pytest.approx(st.binomtest(9, 11, 0.5).pvalue)


def test_pairs_needed_is_the_fewest_that_reach_alpha():
    from benchmarks.report.stats import pairs_needed

    assert pairs_needed() == 6
    assert pairs_needed(alpha=1.0) == 1
    assert pairs_needed(1, alpha=0.0625) == 5  # 2 / 2**5 reaches 0.0625 exactly


def test_smallest_p_and_too_small_for_every_test():
    from benchmarks.report.stats import smallest_p, too_small

    assert smallest_p("mann-whitney", 3, 3) == pytest.approx(0.1)
    assert smallest_p("mann-whitney", 3) == 1.0 and smallest_p("mann-whitney", 0, 3) == 1.0
    assert smallest_p("wilcoxon", 5) == smallest_p("mcnemar", 5) == smallest_p("sign", 5) \
        == pytest.approx(0.0625)
    assert smallest_p("wilcoxon", 0) == 1.0
    with pytest.raises(ValueError, match="unknown test 'x'"):
        smallest_p("x", 3)
    assert too_small("mann-whitney", 3).startswith("n = 3 and 0:")
    assert too_small("fisher", 2, 2).startswith("n = 2 and 2:")
    for test in ("wilcoxon", "mcnemar", "sign"):
        assert too_small(test, 3).startswith("3 pairs:"), test
    assert "McNemar" in too_small("mcnemar", 3) and "sign test" in too_small("sign", 3)
    assert too_small("wilcoxon", 5, alpha=0.0625) is None  # reaching alpha is enough


def test_holm_caps_at_one_and_pairs_are_pairs():
    from benchmarks.report.stats import holm, pairs

    assert holm([0.6, 0.7]) == [1.0, 1.0]
    assert pairs([1, 2, 3]) == [(1, 2), (1, 3), (2, 3)]
