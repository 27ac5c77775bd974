"""The rank comparison of the joins check (``analysis.ranks``) against brute-force counting."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis.ranks import midranks, superiority


def brute_force(ours: list[float], reference: list[float]) -> tuple[float, float]:
    """The share and two-sided p by counting pairs over every labelling of the pooled values."""

    def share(a: list[float], b: list[float]) -> float:
        return sum((x > y) + 0.5 * (x == y) for x in a for y in b) / (len(a) * len(b))

    pooled, n = ours + reference, len(ours)
    observed = share(ours, reference)
    labellings = list(itertools.combinations(range(len(pooled)), n))
    far = 0
    for chosen in labellings:
        a = [pooled[i] for i in chosen]
        b = [pooled[i] for i in range(len(pooled)) if i not in chosen]
        far += abs(share(a, b) - 0.5) >= abs(observed - 0.5) - 1e-12
    return observed, far / len(labellings)


small = st.lists(st.integers(0, 6).map(float), min_size=1, max_size=5)  # few values: many ties


@given(small, small)
def test_the_share_and_its_exact_p_are_what_counting_every_labelling_gives(ours, reference):
    found = superiority(ours, reference)
    share, p = brute_force(ours, reference)
    assert found.share == pytest.approx(share, abs=1e-12)
    assert found.p_two_sided == pytest.approx(p, abs=1e-12)
    swapped = superiority(reference, ours)
    assert found.share + swapped.share == pytest.approx(1.0)
    assert found.p_two_sided == pytest.approx(swapped.p_two_sided)


def test_four_values_all_above_four_others_are_the_two_most_extreme_of_70_labellings():
    found = superiority([5.0, 6.0, 7.0, 8.0], [1.0, 2.0, 3.0, 4.0])
    assert found.share == 1.0 and found.p_two_sided == pytest.approx(2 / 70)
    assert superiority([1.0, 2.0], [1.0, 2.0]).p_two_sided == 1.0


def test_tied_values_share_the_mean_of_their_ranks():
    import numpy as np

    assert list(midranks(np.array([3.0, 1.0, 3.0, 2.0]))) == [3.5, 1.0, 3.5, 2.0]
    with pytest.raises(ValueError, match="at least one value"):
        superiority([], [1.0])
