"""One BLAS thread inside the solver's small linear algebra, the user's setting restored after."""

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_info, threadpool_limits

from beam_env.physics.blas_threads import one_blas_thread


def _blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


def test_one_thread_inside_and_the_setting_restored_after():
    assert _blas_threads(), "numpy and scipy load an OpenBLAS that threadpoolctl finds"
    with threadpool_limits(limits=2, user_api="blas"):  # the user's setting
        before = _blas_threads()
        with one_blas_thread():
            assert set(_blas_threads()) == {1}
        assert _blas_threads() == before


def test_expm_gives_the_same_numbers_on_one_thread():
    """What the solver limits (a batched expm of the Van Loan systems) is the same bit for bit."""
    a = np.random.default_rng(0).normal(size=(300, 7, 7)) * 0.3
    with threadpool_limits(limits=2, user_api="blas"):
        threaded = scipy.linalg.expm(a)
        with one_blas_thread():
            single = scipy.linalg.expm(a)
    np.testing.assert_array_equal(single, threaded)
