"""
What the estimators of the table and of its contacts share.

Why an observation was not learnt from (:class:`Rejection`, counted by its value), and the
two pieces of a friction that may stick: the threshold r* above which a strike's outcome no
longer depends on μ (a stick says only μ ≥ r*), and the moments of the Gaussian truncated
at that floor.
"""
import enum
import math

import numpy as np
from scipy.stats import norm

__all__ = ['Rejection', 'same_outcome', 'stick_threshold', 'truncated_normal', 'STICK_RTOL']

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
}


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
