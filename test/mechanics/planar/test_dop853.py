"""The written-out DOP853 step of the planar slide, against scipy and exact solutions."""
import math

from impulse_ros.mechanics.planar import dop853
import numpy as np
import pytest
from scipy.integrate import DOP853


def rotation(t, y):
    """Return the harmonic oscillator's slope: its exact solution is the unit rotation."""
    return [-y[1], y[0]]


def pendulum(t, y):
    """Return f of a nonlinear, non-autonomous system (a forced pendulum)."""
    return [y[1], -math.sin(y[0]) + 0.3 * math.cos(t)]


def test_tableau_is_scipys():
    c = np.asarray(DOP853.C)
    assert np.array(dop853.C) == pytest.approx(c[:12], abs=1e-15)
    a = np.zeros((12, 12))
    for i, row in enumerate(dop853.A):
        for j, v in row.items():
            a[i, j] = v
    assert a == pytest.approx(np.asarray(DOP853.A)[:12, :12], abs=1e-14)
    for mine, theirs in ((dop853.B, DOP853.B), (dop853.E5, DOP853.E5), (dop853.E3, DOP853.E3)):
        dense = np.zeros(len(theirs))
        for j, v in mine.items():
            dense[j] = v
        assert dense == pytest.approx(np.asarray(theirs), abs=1e-14)
    # Consistency: Σ b = 1, row sums of A are the nodes, the estimators annihilate constants.
    assert sum(dop853.B.values()) == pytest.approx(1.0, abs=1e-14)
    for i in range(1, 12):
        assert sum(dop853.A[i].values()) == pytest.approx(dop853.C[i], abs=1e-14)
    assert sum(dop853.E5.values()) == pytest.approx(0.0, abs=1e-14)
    assert sum(dop853.E3.values()) == pytest.approx(0.0, abs=1e-14)


def test_one_step_matches_scipy_dop853():
    y0, t0, h = [0.4, -0.2], 0.3, 0.25
    solver = DOP853(pendulum, t0, y0, t_bound=10.0, first_step=h, rtol=1e3, atol=1e3)
    solver.step()
    assert solver.t == pytest.approx(t0 + h, abs=1e-15)
    y1, f1, e5, e3 = dop853.step(pendulum, t0, y0, pendulum(t0, y0), h)
    assert y1 == pytest.approx(solver.y, abs=1e-15)
    assert f1 == pytest.approx(pendulum(t0 + h, y1), abs=0.0)
    k = np.asarray(solver.K)                       # scipy's stages of the step just taken
    assert e5 == pytest.approx(k.T @ np.asarray(DOP853.E5), abs=1e-15)
    assert e3 == pytest.approx(k.T @ np.asarray(DOP853.E3), abs=1e-15)


def test_eighth_order_on_an_exact_solution():
    def error(n, t_end=2.0):
        y, f, h = [1.0, 0.0], [0.0, 1.0], t_end / n
        for k in range(n):
            y, f, _, _ = dop853.step(rotation, k * h, y, f, h)
        return math.hypot(y[0] - math.cos(t_end), y[1] - math.sin(t_end))
    ratios = [error(n) / error(2 * n) for n in (4, 8)]
    for r in ratios:
        assert 2 ** 7.5 < r < 2 ** 9.5


def test_error_estimate_is_of_eighth_order_and_bounds_the_local_error():
    # Hairer's err = h Σε5² / √(Σε5² + 0.01 Σε3²) with ε5 = O(h⁵), ε3 = O(h³): err = O(h⁸),
    # of the size of the true local error of the 8th-order solution (sc = 1 here).
    est, true = [], []
    for h in (0.4, 0.2, 0.1):
        y1, _, e5, e3 = dop853.step(rotation, 0.0, [1.0, 0.0], [0.0, 1.0], h)
        est.append(dop853.error_norm(e5, e3, [1.0, 1.0], h))
        true.append(math.hypot(y1[0] - math.cos(h), y1[1] - math.sin(h)))
    for a, b in zip(est, est[1:]):
        assert 2 ** 7 < a / b < 2 ** 9.5
    for e, t in zip(est, true):
        assert t < e < 1e4 * t


def test_error_norm_is_hairers_and_scipys():
    e5, e3, sc, h = [1e-9, -3e-9], [2e-7, 1e-7], [0.5, 2.0], -0.1
    s5 = (1e-9 / 0.5) ** 2 + (3e-9 / 2.0) ** 2
    s3 = (2e-7 / 0.5) ** 2 + (1e-7 / 2.0) ** 2
    expected = 0.1 * s5 / math.sqrt((s5 + 0.01 * s3) * 2)
    assert dop853.error_norm(e5, e3, sc, h) == pytest.approx(expected)
    assert dop853.error_norm([0.0, 0.0], e3, sc, h) == 0.0


def test_step_function_is_built_once_per_size_and_checked():
    assert dop853.step_function(3) is dop853.step_function(3)
    assert dop853.step_function(3) is not dop853.step_function(4)
    with pytest.raises(ValueError, match='n must be'):
        dop853.step_function(0)
