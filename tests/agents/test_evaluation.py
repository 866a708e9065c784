"""beam_agents.evaluation.episodes: the one copy of the statistics the scripts report."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import evaluate
from beam_agents.evaluation.episodes import mean_ci, paired_difference, relative_gains, summarize


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=40))
def test_mean_ci_is_the_student_t_interval(values):
    mean, half = mean_ci(values)
    v = np.asarray(values)
    assert mean == pytest.approx(v.mean(), abs=1e-9)
    if v.std(ddof=1) > 0:
        lo, hi = stats.t.interval(0.95, v.size - 1, loc=v.mean(), scale=stats.sem(v))
        assert (mean - half, mean + half) == pytest.approx((lo, hi), rel=1e-9, abs=1e-9)


def test_one_value_has_no_interval_and_none_is_an_error():
    assert mean_ci([3.0]) == (3.0, 0.0)
    with pytest.raises(ValueError, match="at least one value"):
        mean_ci([])


def test_paired_difference_and_the_scripts_share_one_copy():
    d = paired_difference([1.0, 2.0, 4.0], [0.0, 1.0, 2.0])
    assert d["mean"] == pytest.approx(4.0 / 3.0)
    assert d["relative"] == pytest.approx((4.0 / 3.0) / 1.0)
    assert np.isnan(paired_difference([1.0], [0.0])["relative"])
    assert evaluate.paired_difference is paired_difference and evaluate.summarize is summarize
    assert not hasattr(evaluate, "mean_ci")  # evaluate.py has no statistics of its own (summarize has them)


def test_relative_gains_are_per_seed():
    g = relative_gains([2.0, -1.0, 3.0], [1.0, -2.0, 4.0])
    per_seed = [1.0, 0.5, -0.25]
    assert g["per_seed"] == pytest.approx(per_seed) and g["n"] == 3 and g["wins"] == 2
    mean, half = mean_ci(per_seed)
    assert g["mean"] == pytest.approx(mean) and g["ci95"] == pytest.approx([mean - half, mean + half])
    with pytest.raises(ValueError, match="same seeds"):
        relative_gains([1.0, 2.0], [1.0])
