"""
The re-planning policy's constants and the number of strikes it needs (paper §5.3–5.4).

Residuals
---------
From a rest pose ``s`` the *residual* to the goal is the distance ``d`` [m] and
the rotation ``α = wrap(θ_goal − θ_s)`` [rad].  Its size is the rim measure
``e = max(d, |α| R)`` [m] (how far a rim point has to move), its shape the
ratio ``|α| R / d``.  A residual is *feasible* (class F) when one strike
reaches it, i.e. its ratio is at most ``q``, the ratio at the friction-cone
edge (eq. 38 mapped through Θ/X), and *infeasible* (class I, pure spin
included) otherwise.

Exact scaling (§5.3)
--------------------
The impact is linear in the striker velocity and the rest pose homogeneous of
degree two in the object's velocities, so scaling a residual (d, α) by λ > 0
scales its strike's velocities by √λ and *every* outcome — for every friction
factor, speed factor and direction offset, turned or not — by λ.  Hence the
worst-case error of the single strike for a residual of shape ψ and size e is
exactly ``(p(ψ) e, a(ψ) e / R)`` in (position [m], angle [rad]), with p, a
independent of e.  :func:`policy_constants` computes ``p* = sup p`` and
``a* = sup a`` over the feasible shapes (ratios in [0, q)) with
:func:`.errors.error_bounds` at one size, on a grid clustered at the cone
edge, each sup raised by the largest jump between neighbouring samples (the
numerical part of the argument).  ``E* = max(p*, a*)``.

The proof
---------
The policy (what plan_goal executes, re-planning from every rest pose), with
e_s the success size (:meth:`PolicyConstants.success_size`, policy level) and
γ = :data:`APPROACH_FRACTION`:

* F, bound within tolerance: strike at the goal;
* F, otherwise: approach — strike at the waypoint on the way that leaves a
  tail of size γ e_s (same shape, so its own bound is within γ·tolerance);
* I: two strikes over the bisector point, each leg turning α/2 at ratio
  q/m (leg size ≤ c_L e, c_L = ½ max(m/q, 1)); only the first is executed.

Lemma 1 (one strike).  A strike aimed at pose T leaves the object at T
moved by at most (p e_T', a e_T' / R) with e_T' the strike's own size, so
the new residual has size ≤ e(T) + E e_T' (triangle inequality in the max
norm; wrapping only shrinks α).  Hence, with the level's constants:

* F direct, e ≤ e_s: within tolerance (p e ≤ tol_p, a e ≤ tol_a R);
  otherwise e' ≤ E e;
* F approach: e' ≤ γ e_s + E (e − γ e_s);
* I: e' ≤ (1 + E) c_L e, and the new residual is feasible: its ratio is at
  most (q/m + a)/(1 − p) ≤ q for m ≥ q, (q/m)(1 + a)/(1 − p q/m) ≤ q
  otherwise — exactly the conditions on m in :func:`policy_constants`.

The class after an F strike is unknown, so the recursion takes the worse
of both; whether the policy strikes directly or approaches is decided by
the strike's own bound, so for sizes where both can happen (between e_s
and the size where the *best* shape fits) it takes the worse as well.

Lemma 2 (monotonicity).  Every map above increases with e and the success
test is monotone, so P_n(c, e) does not increase with e (induction on n):
evaluating on a geometric grid with sizes rounded *up* is conservative.

Theorem.  For a bounded model the recursion
N(F, e) = 1 (e ≤ e_s), max(1 + N(·, h(e)), …) and N(I, e) = 1 + N(F, K e),
K = c_L (1 + E*), h(e) = γ e_s + E*(e − γ e_s), terminates when
K (γ + E*(1 − γ)) < 1 (then every map shrinks sizes above e_s), and its
value is the strikes_bound: no realisation of the errors needs more.
A strike for a residual of size e needs at most √e × sup(speed/√size)
(scaling again); states whose strikes (legs: c_L e) could pass the speed
limit, and counts above MAX_COUNT, are counted as failure (P = 0): the
policy splits such strikes (plan_strikes) and nothing is claimed for them.

For a normal model each strike's errors are within the smallest level
k σ that contains all three (rounded up, probability from erf(k/√2)^n),
transitions use that level's constants (the policy's own tail and margin
stay those of ±3σ; above it leg 2 may be infeasible) and errors beyond the
last level count as failure, so P_n is a lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import threading

import numpy as np

from .errors import error_bounds, ErrorModel
from .geometry import Pose2D, wrap_angle
from .striker import Infeasibility, InfeasibleStrike
from .symmetric.strategy import plan_strike, ratio_limit

__all__ = ['PolicyConstants', 'policy_constants', 'residual', 'strike_count_distribution']

#: Fraction of the success size left to the final approach strike (plan_goal's tail).
APPROACH_FRACTION = 0.5
#: Largest number of strikes the count distribution is computed for.
MAX_COUNT = 200
_SHAPES = 21
_GRID_RATIO = 1.01
# Per-strike error levels of a normal model, in standard deviations (all three errors within k σ).
_SIGMA_LEVELS = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 7.0)


@dataclass(frozen=True)
class PolicyConstants:
    """Scale-free constants of the re-planning policy for one object, striker and error model."""

    q: float  #: |α| R / d at the friction-cone edge
    levels: tuple  #: error boxes, as multiples of the model's values (uniform: (1.0,))
    weights: tuple  #: probability of each level per strike (a draw rounds up to a level)
    lost: float  #: probability per strike of errors beyond the last level
    policy_level: int  #: index of the box the policy is designed for (normal: ±3σ)
    p_sup: tuple  #: p* per level (position error / size)
    a_sup: tuple  #: a* per level (angle error × R / size)
    p_min: float  #: smallest p over the shapes at the policy level
    a_min: float  #: smallest a over the shapes at the policy level
    margin: float  #: margin of the two-strike legs (None: none keeps leg 2 feasible)
    speed_per_root: float  #: sup of strike speed / √size [m/s per √m] over the shapes

    @property
    def exact(self):
        """Whether the model has no errors at all."""
        return max(self.p_sup + self.a_sup) == 0.0

    def success_size(self, position_tolerance, angle_tolerance, radius):
        """e_s [m]: every feasible residual of size ≤ e_s is reached within tolerance."""
        i = self.policy_level
        return min(
            position_tolerance / self.p_sup[i] if self.p_sup[i] > 0 else math.inf,
            angle_tolerance * radius / self.a_sup[i] if self.a_sup[i] > 0 else math.inf,
        )

    @property
    def leg_factor(self):
        """c_L: size of each leg of a two-strike plan per unit residual size."""
        return 0.5 * max(self.margin / self.q, 1.0) if self.q > 0 else math.inf


def _unit_goal(ratio, size, radius):
    if ratio <= 1.0:
        return size, ratio * size / radius
    return size / ratio, size / radius


def _sup(values):
    """Return the sampled sup, raised by the largest jump between neighbouring samples."""
    v = np.asarray(values, dtype=float)
    return float(v.max() + (np.max(np.abs(np.diff(v))) if v.size > 1 else 0.0))


def _key(obj):
    # μ too: the ratios are scale-free, but speed_per_root (strike speed / √size) goes as √μ.
    return (obj.mass, obj.radius, obj.inertia, obj.gravity, obj.friction, obj.support.key)


def policy_constants(obj, striker, model: ErrorModel) -> PolicyConstants:
    """Constants of :class:`PolicyConstants` (cached per object shape, striker and model)."""
    key = (_key(obj), striker, model)
    consts = _CACHE.get(key)
    if consts is None:
        consts = _compute(obj, striker, model)   # outside the lock: a thread may prepare
        with _CACHE_LOCK:
            while len(_CACHE) >= _CACHE_SIZE:
                del _CACHE[next(iter(_CACHE))]   # the oldest: those prepared last are kept
            _CACHE[key] = consts
    return consts


_CACHE = {}
_CACHE_SIZE = 256
_CACHE_LOCK = threading.Lock()


def _levels(model):
    if model.bounded:
        return (1.0,), (1.0,), 0.0, 0
    sig = [model.friction_spread, model.speed_error, model.direction_error]
    levels = []
    for k in _SIGMA_LEVELS:
        try:
            model.box(k)
        except ValueError:
            break
        levels.append(k)

    def within(k):  # probability that every error is within k σ
        return math.erf(k / math.sqrt(2.0)) ** sum(1 for x in sig if x > 0.0)

    weights, prev = [], 0.0
    for k in levels:
        weights.append(within(k) - prev)
        prev = within(k)
    policy = min(range(len(levels)), key=lambda i: abs(levels[i] - 3.0)) if levels else 0
    return tuple(levels), tuple(weights), 1.0 - prev, policy


def _shape_plans(obj, striker, q):
    """Single strikes for residuals of every sampled shape, at one size small enough for speed."""
    t = np.linspace(0.0, 1.0, _SHAPES)
    ratios = q * (1.0 - (1.0 - t) ** 2) * (1.0 - 1e-9)
    size = obj.radius
    for _ in range(8):
        try:
            plans = []
            for ratio in ratios:
                d, a = _unit_goal(float(ratio), size, obj.radius)
                plans.append(
                    plan_strike(obj, striker, Pose2D(0.0, 0.0, 0.0), Pose2D(d, 0.0, a), rotation=a)
                )
            return plans, size
        except InfeasibleStrike as exc:
            if Infeasibility.MAX_SPEED not in exc.causes:
                raise
            size *= 1e-2
    raise InfeasibleStrike('no strike of any shape fits under the speed limit',
                           Infeasibility.MAX_SPEED)


def _compute(obj, striker, model):
    q = ratio_limit(obj, striker)
    levels, weights, lost, policy = _levels(model)
    plans, size = _shape_plans(obj, striker, q)
    return _finish(obj, striker, model, q, levels, weights, lost, policy, plans, size)


def _finish(obj, striker, model, q, levels, weights, lost, policy, plans, size):
    p_sup, a_sup = [], []
    p_pol = a_pol = None
    for i, k in enumerate(levels):
        box = model.box(k) if not model.bounded else model
        rows = [error_bounds(obj, striker, p, box) for p in plans]
        ps = [b.position / size for b in rows]
        as_ = [b.angle * obj.radius / size for b in rows]
        p_sup.append(_sup(ps))
        a_sup.append(_sup(as_))
        if i == policy:
            p_pol, a_pol = ps, as_
    if not levels:  # even 0.5 σ leaves the model's ranges: nothing can be guaranteed
        return PolicyConstants(q, (), (), 1.0, 0, (math.inf,), (math.inf,), 0, 0, None, 0)
    ps_, as_ = p_sup[policy], a_sup[policy]
    # Margin keeping leg 2 of a two-strike plan feasible after leg 1's worst error (see
    # strike_count_distribution): m ≥ 1/(1 − p* − a*/q) when m ≥ q, m ≥ 1 + a* + p* q otherwise.
    den = 1.0 - ps_ - as_ / q if q > 0 else -1.0
    margin = None
    if den > 0.0:
        margin = 1.02 * max(1.02, 1.0 / den, 1.0 + as_ + ps_ * q)
    speed = max(p.strike.speed for p in plans) / math.sqrt(size)
    return PolicyConstants(
        q,
        levels,
        weights,
        lost,
        policy,
        tuple(p_sup),
        tuple(a_sup),
        float(min(p_pol)),
        float(min(a_pol)),
        margin,
        speed,
    )


def residual(obj, start: Pose2D, goal: Pose2D):
    """(size e [m], ratio |α| R / d) of the residual from ``start`` to ``goal``."""
    d = start.distance_to(goal)
    a = abs(wrap_angle(goal.theta - start.theta)) * obj.radius
    return max(d, a), (a / d if d > 0 else math.inf)


def strike_count_distribution(
    consts: PolicyConstants, size, ratio, position_tolerance, angle_tolerance, radius, max_speed
):
    """
    Lower bounds P_n on the probability of being within tolerance after at most n strikes.

    Returns the array (P_0 … P_MAX_COUNT) for a residual of ``size`` e0 [m] and
    ``ratio`` |α| R / d under the re-planning policy of
    :func:`.planning.plan_goal`.  For a bounded model P_n is 0 or 1 and the
    first n with P_n = 1 is a worst-case bound (a theorem, given the sampled
    sups of :func:`policy_constants`); for a normal model they bound the
    distribution of the number of strikes from below.

    The policy, its lemmas and the theorem behind the bound are in the module docstring
    ("The proof").
    """
    tol_ar = angle_tolerance * radius
    e_s = consts.success_size(position_tolerance, angle_tolerance, radius)
    out = np.zeros(MAX_COUNT + 1)
    if size <= 0.0:
        out[:] = 1.0
        return out
    c_leg = _leg_factor(consts)
    if consts.speed_per_root > 0.0:
        e_speed = (max_speed / consts.speed_per_root) ** 2 / max(1.0, c_leg)
    else:
        e_speed = math.inf
    finite_es = e_s if math.isfinite(e_s) else size
    grid = _SizeGrid(min(size, finite_es) * 1e-3, min(max(size, finite_es) * 1e3, e_speed))
    if size > grid.hi:
        return out
    moves = _moves(consts, grid, e_s, c_leg, position_tolerance, tol_ar)
    e_direct = min(
        position_tolerance / consts.p_min if consts.p_min > 0 else math.inf,
        tol_ar / consts.a_min if consts.a_min > 0 else math.inf,
    )
    can_direct = grid.sizes <= e_direct * (1 + 1e-12)
    can_approach = grid.sizes > e_s * (1 - 1e-12)
    start = ('F' if ratio < consts.q * (1 - 1e-9)
             else 'I' if ratio > consts.q * (1 + 1e-9) else 'either')
    return _recurse(out, moves, can_direct, can_approach, int(grid.index(np.array([size]))[0]),
                    start, consts.lost)


def _leg_factor(consts):
    """c_L of the two-leg strike I (module docstring, Lemma 1); ∞ with no striker friction."""
    if consts.q <= 0.0:
        return math.inf  # no friction at the striker: nothing turns the object
    return consts.leg_factor if consts.margin is not None else 0.5 * 1.02 / consts.q


class _SizeGrid:
    """Geometric grid of residual sizes [m] from ``lo`` up to about ``hi`` (ratio _GRID_RATIO)."""

    def __init__(self, lo, hi):
        self.lo, self.hi = lo, hi
        if hi < lo:
            self.n, self.sizes = 0, np.zeros(0)
            return
        self.n = int(math.ceil(math.log(hi / lo) / math.log(_GRID_RATIO))) + 1
        self.sizes = lo * _GRID_RATIO ** np.arange(self.n)

    def index(self, x):
        """Grid indices of sizes ``x`` rounded *up* (Lemma 2: conservative); −1 beyond it."""
        x = np.where(np.isfinite(x), x, 2.0 * self.sizes[-1])
        j = np.ceil(np.log(np.maximum(x, self.lo) / self.lo) / math.log(_GRID_RATIO) - 1e-9)
        j = np.minimum(j, self.n - 1).astype(int)
        return np.where(x > self.sizes[-1] * (1 + 1e-12), -1, j)


def _moves(consts, grid, e_s, c_leg, tol_p, tol_ar):
    """Per error level: (weight, success mask, idx direct, idx approach, idx leg, leg → F)."""
    sizes, tail = grid.sizes, APPROACH_FRACTION * e_s if math.isfinite(e_s) else 0.0
    moves = []
    for i, w in enumerate(consts.weights):
        big_e = max(consts.p_sup[i], consts.a_sup[i])
        ok = (consts.p_sup[i] * sizes <= tol_p) & (consts.a_sup[i] * sizes <= tol_ar)
        moves.append((w, ok, grid.index(big_e * sizes),
                      grid.index(tail + big_e * np.maximum(sizes - tail, 0.0)),
                      grid.index((1.0 + big_e) * c_leg * sizes),
                      consts.margin is not None and i <= consts.policy_level))
    return moves


def _recurse(out, moves, can_direct, can_approach, j0, start, lost):
    """Fill ``out`` with P_n, n = 1 … MAX_COUNT, by the recursion of the Theorem."""
    n_grid = len(can_direct)
    pf, pi = np.zeros(n_grid), np.zeros(n_grid)
    for n in range(1, MAX_COUNT + 1):
        worst = np.append(np.minimum(pf, pi), 0.0)  # index −1: lost
        pf_ext = np.append(pf, 0.0)
        direct, approach, leg = np.zeros(n_grid), np.zeros(n_grid), np.zeros(n_grid)
        for w, ok, i_dir, i_app, i_leg, leg_f in moves:
            direct += w * np.where(ok, 1.0, worst[i_dir])
            approach += w * worst[i_app]
            leg += w * (pf_ext[i_leg] if leg_f else worst[i_leg])
        new_f = np.minimum(
            np.where(can_direct, direct, np.inf), np.where(can_approach, approach, np.inf)
        )
        new_f = np.where(np.isfinite(new_f), new_f, 0.0)
        if np.array_equal(new_f, pf) and np.array_equal(leg, pi):
            out[n:] = out[n - 1]       # a fixed point of the recursion: nothing changes more
            break
        pf, pi = new_f, leg
        out[n] = {'F': pf[j0], 'I': pi[j0]}.get(start, min(pf[j0], pi[j0]))
        if out[n] >= 1.0 - 1e-15 and lost == 0.0:
            out[n:] = 1.0
            break
        if out[n] >= 0.999 and out[n] - out[n - 1] < 1e-12:  # converged: the rest is flat
            out[n:] = out[n]
            break
    return out
