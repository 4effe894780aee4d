"""
What the estimators of the table and of its contacts share.

Why an observation was not learnt from (:class:`Rejection`, counted by its value); the
innovation gate and the covariance widened past it (:func:`widen_covariance`); and the two
pieces of a friction that may stick: the threshold r* above which a strike's outcome no
longer depends on μ (a stick says only μ ≥ r*), and the moments of the Gaussian truncated
at that floor.
"""
import enum
import math

import numpy as np
from scipy.optimize import brentq
from scipy.stats import chi2, norm

__all__ = ['Rejection', 'same_outcome', 'stick_threshold', 'truncated_normal', 'widen_covariance',
           'GATE_PROBABILITY', 'STICK_RTOL']

GATE_PROBABILITY = 0.999   #: χ² quantile of the innovation gate
STICK_RTOL = 1e-9          #: outcomes this close are the same regime (stuck at either μ)


class Rejection(enum.Enum):
    """Why an observation was not learnt from (the value is the key counted)."""

    UNINFORMATIVE = 'uninformative'
    MOVED_NOTHING = 'moved_nothing'
    BUMP = 'bump'
    INNOVATION = 'innovation'
    INCONSISTENT = 'inconsistent'
    RANGE = 'out_of_range'
    MODEL = 'model_failed'
    CONFOUNDED = 'confounded'

    @property
    def description(self):
        """One line for people."""
        return _WHY[self]


_WHY = {
    Rejection.UNINFORMATIVE: 'nothing observed depends on the parameters',
    Rejection.MOVED_NOTHING: 'the object came to rest where it started',
    Rejection.BUMP: 'the track stopped and moved again: not one slide',
    Rejection.INNOVATION: 'beyond the innovation gate; σ widened, the next strikes decide',
    Rejection.INCONSISTENT: 'no change of the learnt parameters explains it (an outlier)',
    Rejection.RANGE: 'the update would leave the declared parameter ranges',
    Rejection.MODEL: 'the forward model failed on it',
    Rejection.CONFOUNDED: ('a shot made before the surface and striker were known: their '
                           "errors would pass for the contacts'"),
}


def widen_covariance(jac, innovation, cov, noise, free, suspect):
    """
    Return the covariance widened so that ``innovation`` is plausible, or None.

    P + q D (D: the ``free`` parameters, q ≤ 1: at most an e-fold change in one
    observation), with S = J (P + q D) Jᵀ + R.  A first observation beyond the gate
    (``suspect`` False) may be an outlier: q makes d² equal the gate, so σ grows only as far
    as that observation needs to be possible.  A second in a row says the table changed: q
    makes d² equal its expectation, the number of rows (covariance matching, Mehra 1972).
    None where even q = 1 cannot bring d² inside the gate: no change explains it.
    """
    rows = len(innovation)
    gate = chi2.ppf(GATE_PROBABILITY, rows)
    lift = np.diag([1.0 if j in free else 0.0 for j in range(len(cov))])

    def d2(q):
        s = jac @ (cov + q * lift) @ jac.T + noise
        return float(innovation @ np.linalg.solve(s, innovation))
    if d2(1.0) > gate:
        return None
    target = rows if suspect else gate
    q = 1.0 if d2(1.0) >= target else brentq(lambda q: d2(q) - target, 0.0, 1.0, xtol=1e-9)
    return cov + q * lift


def same_outcome(h, ref):
    """Whether two predicted outcomes are the same regime (equal to ``STICK_RTOL``)."""
    return bool(np.allclose(h, ref, rtol=STICK_RTOL, atol=1e-12))


def stick_threshold(sticks, low, high, tol=1e-3):
    """Bisect for ln r* between ``low`` (slips) and ``high`` (sticks, if anything does)."""
    if not sticks(high):
        return high
    while high - low > tol:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if sticks(mid) else (mid, high)
    return high


def truncated_normal(m, s, low):
    """Mean and σ of N(m, s²) truncated to [low, ∞) (moments of the truncated normal)."""
    a = (low - m) / s
    if a < -8.0:
        return m, s
    lam = math.exp(norm.logpdf(a) - norm.logsf(a))
    var = s * s * max(1.0 + a * lam - lam * lam, 1e-12)
    return m + s * lam, math.sqrt(var)
