"""
Learning the contacts: restitution and friction of the cushions and between objects.

A bank shot's rest depends on the cushion's e and μ (Routh's impact against a body of
infinite mass, §4), a carom's on the objects' (the A–B impact).  Each shot is an experiment,
as a free slide is for :class:`~.estimator.TableEstimator`: with

    φ = (ln(1 + e_c), ln μ_c, ln(1 + e_o), ln μ_o)

(c the cushions, o between objects) the scene's exact simulation of the strike as commanded
(:func:`~..mechanics.scene.shots.play_strike`) predicts the target's rest h(φ) = (x, y, θ),
and an iterated extended Kalman filter (Gauss–Newton on the posterior, log-normal prior)
updates φ and its covariance from the tracked rest.  Only the parameters of the contacts the
shot planned are free: a bank shot says nothing of the objects, a carom nothing of the
cushions.  The surface μ and the striker's e and μ_s are the table estimator's, learnt from
free slides, which see them better; their uncertainty, the configured per-strike errors and
the tracker's error of the start pose enter as measurement noise (a Schmidt "consider"
filter, Simon 2006 §7.5), so what a shot cannot tell apart from them is not learnt as a
contact's.  As for the slides, an observation beyond the χ² gate moves no estimate (the
second in a row widens σ), and the estimate never leaves the declared ranges.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
import math

import numpy as np
from scipy.stats import chi2, norm

from .learning import (GATE_PROBABILITY, Rejection, same_outcome, stick_threshold,
                       truncated_normal, widen_covariance)
from ..mechanics import Pose2D, Strike, Striker, wrap_angle
from ..mechanics.scene.shots import play_strike, ShotRefused, unplanned

__all__ = ['ContactEstimate', 'ContactEstimator', 'ShotNoise', 'ShotRecord', 'NAMES']

#: the contact parameters, named as the parameters that configure them
NAMES = ('table.restitution', 'table.friction', 'scene.restitution', 'scene.friction')
CUSHION, OBJECT = (0, 1), (2, 3)    #: the indices of each contact's (e, μ) in φ
MU_FLOOR = 1e-3                     #: μ below this is learnt as this (ln μ must exist)
#: the declared ranges (e ∈ [0, 1], μ ∈ [0, 2] as the parameters declare them) in φ
LOG_RANGES = (np.array([0.0, math.log(MU_FLOOR)] * 2), np.full(4, math.log(2.0)))
#: prior σ of ln(1 + e) and of ln μ: a configured e is known far better than ±30 % of 1 + e
PRIOR_SIGMA = (0.1, 0.3)
MIN_LOG_SIGMA = 1e-3                #: smallest σ a calibration file may claim
TRUST = 5.0                         #: prior σ an iterate may move: beyond, it is an outlier
FD_STEP = 1e-4                      #: step in φ of the finite-difference Jacobian
SLIP_MARGIN = 0.02                  #: a slip's ln μ is linearised this far below its r*
DECISIVE = 100.0                    #: Bayes factor of a stick over a slip that sets a μ floor
RIM_TOLERANCE = 0.05                #: a moved start is struck this far (× R) off its boundary


@dataclass(frozen=True)
class ShotRecord:
    """
    A shot as it was struck: enough to play it again with other contact parameters.

    ``bodies`` {name: (body, pose)} are the shot's own (the cue first in a carom) where the
    plan started; ``contacts`` the plan's (:attr:`StrikePlan.contacts`); ``world`` the one
    it was planned in (its table and contact parameters).
    """

    world: object
    bodies: dict
    struck: str
    target: str
    striker: Striker
    strike: object
    contacts: tuple

    def free(self):
        """
        Return the indices of φ the target's rest depends on.

        Those of the planned contacts the target takes part in, as :func:`_predict` holds
        it to them: a carom's cue meeting a cushion after it has struck moves no target.
        """
        walls = {w.name for w in self.world.table.walls} if self.world.table else set()
        own = [pair for pair in self.contacts if self.target in pair]
        out = []
        if any(pair[1] in walls for pair in own):
            out += CUSHION
        if any(pair[1] not in walls for pair in own):
            out += OBJECT
        return tuple(out)


@dataclass(frozen=True)
class ShotNoise:
    """What else moves a shot's rest: standard deviations of what the filter considers."""

    start_position: float      #: [m] error of the struck body's start position, per axis
    start_angle: float         #: [rad] of its yaw
    rest_position: float       #: [m] error of the target's tracked rest position, per axis
    rest_angle: float          #: [rad] of its yaw
    friction: float            #: σ of ln μ of the surface (learnt and per strike)
    restitution: float         #: σ of ln(1 + e) of the striker
    striker_friction: float    #: σ of ln μ_s
    speed: float               #: relative σ of the striker's speed
    direction: float           #: [rad] σ of the striker's direction


@dataclass(frozen=True)
class ContactEstimate:
    """Estimated (e_c, μ_c, e_o, μ_o) with standard deviations (in their own units)."""

    values: tuple
    sigmas: tuple
    updates: int
    rejected: tuple = ()       #: (reason, count) pairs of shots not learnt from

    def as_values(self):
        """Diagnostic key → value: each parameter and its ``_sigma``, updates, rejections."""
        out = {}
        for name, value, sigma in zip(NAMES, self.values, self.sigmas):
            out[name], out[name + '_sigma'] = value, sigma
        out['contact_updates'] = self.updates
        out['contact_rejected'] = sum(n for _, n in self.rejected)
        out.update((f'contact_rejected_{reason}', n) for reason, n in self.rejected)
        return out


def _values(mean):
    """Return (e_c, μ_c, e_o, μ_o) of φ = ``mean``."""
    e = [min(max(math.expm1(mean[j]), 0.0), 1.0) for j in (0, 2)]
    return e[0], math.exp(mean[1]), e[1], math.exp(mean[3])


def _pack(values):
    e_c, mu_c, e_o, mu_o = values
    return np.array([math.log1p(e_c), math.log(max(mu_c, MU_FLOOR)),
                     math.log1p(e_o), math.log(max(mu_o, MU_FLOOR))])


class ContactEstimator:
    """
    Iterated-EKF estimate of φ (module docstring) from completed shots.

    ``cushion`` and ``objects`` are the configured (e, μ): the prior, with σ
    ``PRIOR_SIGMA``; ``process_sigma`` lets the estimate follow a changing table and
    ``model_floor`` is the relative scatter of a rest no parameter explains.
    """

    def __init__(self, cushion=(0.8, 0.2), objects=(0.9, 0.1), process_sigma=0.003,
                 model_floor=0.002):
        self.process_sigma, self.model_floor = process_sigma, model_floor
        self.rejected = Counter()       #: Rejection.value → shots refused
        self.suspect = False            #: the last shot was beyond the gate
        self.configured, self.updates = None, 0
        self.floors = [-math.inf] * 4   #: ln μ is at least this (the largest r* that stuck)
        self.prior(cushion, objects)

    def prior(self, cushion, objects):
        """Start from the configured (e, μ) of ``cushion`` and ``objects``, unless learnt."""
        configured = tuple(float(v) for v in (*cushion, *objects))
        if self.configured == configured or self.updates:
            return
        self.configured = configured
        self.mean = _pack(configured)
        self.cov = np.diag([PRIOR_SIGMA[0] ** 2, PRIOR_SIGMA[1] ** 2] * 2)
        self.updates, self.floors = 0, [-math.inf] * 4

    # -- state ---------------------------------------------------------------------
    def values(self):
        """Return the estimate of (e_c, μ_c, e_o, μ_o), each μ above its stick floor."""
        mean = self.mean.copy()
        for j in (CUSHION[1], OBJECT[1]):
            mean[j] = self._friction_log(j)[0]
        return _values(mean)

    def sigmas(self):
        """Return the standard deviations of (e_c, μ_c, e_o, μ_o) in their own units."""
        e_c, mu_c, e_o, mu_o = self.values()
        sd = np.sqrt(np.diag(self.cov))
        return ((1.0 + e_c) * sd[0], mu_c * self._friction_log(1)[1], (1.0 + e_o) * sd[2],
                mu_o * self._friction_log(3)[1])

    def estimate(self) -> ContactEstimate:
        """Return the current values and their standard deviations."""
        return ContactEstimate(self.values(), self.sigmas(), self.updates,
                               tuple(sorted(self.rejected.items())))

    def world(self, world, sigmas=2.0):
        """Return ``world`` with the estimate's contacts, ± ``sigmas`` σ as its contact errors."""
        e_c, mu_c, e_o, mu_o = self.values()
        s = [sigmas * v for v in self.sigmas()]
        return world.with_contacts((e_c, mu_c), (e_o, mu_o), ((s[0], s[1]), (s[2], s[3])))

    def to_dict(self):
        """JSON-ready state (for the calibration file)."""
        return {'mean': self.mean.tolist(), 'covariance': self.cov.tolist(),
                'updates': self.updates, 'names': list(NAMES),
                'friction_floors': [math.exp(v) for v in self.floors]}

    def load_dict(self, data):
        """Restore :meth:`to_dict` output; ValueError naming what is wrong, nothing changed."""
        try:
            mean = np.asarray(data['mean'], dtype=float)
            cov = np.asarray(data['covariance'], dtype=float)
            updates = data.get('updates', 0)
        except (KeyError, OverflowError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f'calibration contacts are not a numeric state ({exc})') from None
        if list(data.get('names', NAMES)) != list(NAMES):
            raise ValueError(f'calibration contacts must be {list(NAMES)}')
        if mean.shape != (4,) or cov.shape != (4, 4) or not (
                np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))):
            raise ValueError('calibration contacts must have a finite 4-vector mean and 4×4 '
                             'covariance')
        if np.any(mean < LOG_RANGES[0] - 1e-9) or np.any(mean > LOG_RANGES[1] + 1e-9):
            raise ValueError('calibration contacts lie outside e ∈ [0, 1], μ ∈ '
                             f'[{MU_FLOOR:g}, 2]')
        cov = 0.5 * (cov + cov.T)
        if np.any(np.diag(cov) < MIN_LOG_SIGMA ** 2) or np.any(np.linalg.eigvalsh(cov) <= 0):
            raise ValueError(f'calibration contacts σ must be at least {MIN_LOG_SIGMA:g} and '
                             'the covariance positive definite')
        if isinstance(updates, bool) or not isinstance(updates, int) or updates < 0:
            raise ValueError(f'calibration contacts updates must be a whole number; got '
                             f'{updates!r}')
        floors = data.get('friction_floors', [0.0] * 4)
        if (not isinstance(floors, list) or len(floors) != 4 or not all(
                isinstance(v, (int, float)) and 0.0 <= v <= 2.0 for v in floors)):
            raise ValueError(f'calibration contacts friction_floors must be four values in '
                             f'[0, 2]; got {floors!r}')
        self.mean, self.cov, self.updates = mean, cov, updates
        self.floors = [math.log(v) if v > 0.0 else -math.inf for v in floors]

    # -- learning ------------------------------------------------------------------
    def reject(self, reason: Rejection) -> Rejection:
        """Count a shot refused for ``reason``; return the reason."""
        self.rejected[reason.value] += 1
        return reason

    def update(self, shot: ShotRecord, rest: Pose2D, noise: ShotNoise, iterations=4):
        """
        Fold one completed shot into the estimate; None when learnt, else the Rejection.

        ``rest`` is the target's tracked rest, ``noise`` what else moves it.  The contact's
        regime (its friction stuck or slipped, :meth:`_regimes`) is chosen by the evidence.
        """
        free = shot.free()
        if not free:
            return self.reject(Rejection.UNINFORMATIVE)
        z = np.array([rest.x, rest.y, rest.theta])
        prior_cov = self.cov + np.eye(4) * self.process_sigma ** 2
        reach = TRUST * np.sqrt(np.diag(prior_cov))
        box = (np.maximum(self.mean - reach, LOG_RANGES[0]),
               np.minimum(self.mean + reach, LOG_RANGES[1]))
        try:
            h0 = _predict(shot, self.mean)
            if h0 is None:
                return self.reject(Rejection.MODEL)
            r = _noise_cov(shot, self.mean, h0, noise, self.model_floor)
            fits = [_fit(shot, z, self.mean, prior_cov, r, regime, box, iterations)
                    for regime in self._regimes(shot, free)]
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return self.reject(Rejection.MODEL)
        fits = [f for f in fits if f is not None]
        if not fits:
            return self.reject(Rejection.MODEL)
        fit = max(fits, key=lambda f: f.evidence)
        if fit.d2 > chi2.ppf(GATE_PROBABILITY, 3):
            return self.reject(self._widen(prior_cov, r, fit))
        self.suspect = False
        if any(abs(fit.mean[j] - box[k][j]) <= 1e-12
               and abs(box[k][j] - LOG_RANGES[k][j]) > 1e-12
               for j in fit.regime.free for k in (0, 1)):
            return self.reject(Rejection.INCONSISTENT)   # held at TRUST σ: no table explains it
        self.mean, self.cov = fit.mean, fit.cov
        self.updates += 1
        regime = fit.regime
        decisive = all(f.evidence <= fit.evidence - math.log(DECISIVE)
                       for f in fits if f is not fit)
        if regime.held is not None and regime.threshold is not None and decisive:
            self.floors[regime.held] = max(self.floors[regime.held], regime.threshold)
        return None

    def _friction_log(self, j):
        """Mean and σ of ln μ (index ``j``): the Gaussian state truncated at its stick floor."""
        m, s = float(self.mean[j]), math.sqrt(max(float(self.cov[j, j]), 0.0))
        if self.floors[j] == -math.inf or s <= 0.0:
            return m, s
        return truncated_normal(m, s, self.floors[j])

    def _regimes(self, shot, free):
        """
        Return the shot's possible regimes: its contact's friction slipped, or stuck.

        A contact that sticks for μ ≥ r* has the outcome of μ at the top of its range.
        Where it sticks even at the low end of what μ may be, μ is not observed; otherwise
        r* is found by bisection and both are weighed, the slip with μ measured below r*
        (:class:`~.estimator.TableEstimator` does the same for the striker's μ_s).
        """
        frictions = [j for j in free if j in (CUSHION[1], OBJECT[1])]
        if not frictions:
            return [_Regime(free, None, 0.0, None)]
        j = frictions[0]
        top = LOG_RANGES[1][j]
        m, s = self._friction_log(j)

        def sticks(lg):        # another contact played at this μ is no stick of this one
            h = _predict(shot, _pinned(self.mean, j, lg))
            return h is not None and same_outcome(h, stuck)
        stuck = _predict(shot, _pinned(self.mean, j, top))
        low = max(m - 3.0 * s, self.floors[j], LOG_RANGES[0][j])
        others = tuple(k for k in free if k != j)
        if stuck is None or sticks(low):
            return [_Regime(others, j, 0.0, None)]
        threshold = stick_threshold(sticks, low, top)
        state_m, state_s = float(self.mean[j]), math.sqrt(float(self.cov[j, j]))
        log_tail = (norm.logsf(threshold, state_m, state_s)
                    - norm.logsf(self.floors[j], state_m, state_s))
        regimes = [_Regime(free, None, math.log(-math.expm1(log_tail)) if log_tail < 0.0
                           else -math.inf, threshold, j)]
        if threshold < top:
            regimes.append(_Regime(others, j, log_tail, threshold))
        return [g for g in regimes if g.log_prior > -math.inf]

    def _widen(self, prior_cov, r, fit):
        """Widen σ of the free parameters as :meth:`TableEstimator._widen` does; the Rejection."""
        widened = widen_covariance(fit.jac, fit.innovation, prior_cov, r, fit.regime.free,
                                   self.suspect)
        if widened is None:
            return Rejection.INCONSISTENT
        self.suspect, self.cov = True, widened
        return Rejection.INNOVATION


def _predict(shot: ShotRecord, mean, *, friction=1.0, striker=None, speed=1.0, delta=0.0,
             shift=(0.0, 0.0, 0.0)):
    """
    Return the target's rest (x, y, θ) for contacts φ = ``mean``, or None.

    None when the target plays other contacts than the planned ones (its rest is then
    another function of φ; a carom's cue may meet cushions after).  ``friction`` scales the
    surface μ, ``striker`` replaces the shot's, ``speed`` and ``delta`` [rad] scale and turn
    the striker's velocity, ``shift`` moves the struck body's start.
    """
    e_c, mu_c, e_o, mu_o = _values(mean)
    world = shot.world.with_contacts((e_c, mu_c), (e_o, mu_o))
    bodies, strike = {}, shot.strike
    for name, (body, pose) in shot.bodies.items():
        if friction != 1.0:
            body = body.with_friction(body.friction * friction)
        if name == shot.struck and shift != (0.0, 0.0, 0.0):
            # The striker meets the world contact it was sent to; the body lies elsewhere,
            # so it is struck at its boundary point nearest that contact.
            pose = Pose2D(pose.x + shift[0], pose.y + shift[1], pose.theta + shift[2])
            found = body.boundary_point(pose, strike.contact, RIM_TOLERANCE * body.radius)
            if found is None:
                return None
            strike = Strike(found[0], found[1], strike.velocity)
        bodies[name] = (body, pose)
    try:
        out = play_strike(world, bodies, shot.struck, striker or shot.striker, strike, speed,
                          delta)
    except (ShotRefused, ValueError):
        return None
    if unplanned([c for c in out.events if shot.target in c.names], shot.contacts):
        return None
    p = out.poses[shot.target]
    return np.array([p.x, p.y, p.theta])


def _difference(h, h0):
    d = h - h0
    d[2] = wrap_angle(d[2])
    return d


def _noise_cov(shot, mean, h0, noise: ShotNoise, floor):
    """
    Return the 3 × 3 covariance of the rest that the contacts do not explain.

    The tracker's error of the rest, and what moving each considered quantity by its σ
    does to the predicted rest (secants: the start pose along x, y and θ, the surface μ,
    the striker's e and μ_s, its speed and direction), and the model floor on the travel.
    """
    s = shot.striker
    p, a = noise.start_position, noise.start_angle
    variants = [{'shift': (p, 0.0, 0.0)}, {'shift': (0.0, p, 0.0)}, {'shift': (0.0, 0.0, a)},
                {'friction': math.exp(noise.friction)},
                {'speed': 1.0 + noise.speed}, {'delta': noise.direction},
                {'striker': Striker(s.friction, min(math.expm1(math.log1p(s.restitution)
                                                               + noise.restitution), 1.0),
                                    s.max_speed)},
                {'striker': Striker(s.friction * math.exp(noise.striker_friction),
                                    s.restitution, s.max_speed)}]
    cov = np.diag([noise.rest_position ** 2, noise.rest_position ** 2, noise.rest_angle ** 2])
    for kwargs in variants:
        h = _predict(shot, mean, **kwargs)
        if h is not None:
            d = _difference(h, h0)
            cov += np.outer(d, d)
    start = shot.bodies[shot.target][1]
    travel = math.hypot(h0[0] - start.x, h0[1] - start.y)
    k = floor * travel
    return cov + np.diag([k * k, k * k, floor ** 2 + 1e-6])


def _jacobian(h, mean, h0, free):
    """Return the 3 × 4 finite-difference Jacobian of ``h`` in φ (zero off ``free``)."""
    jac = np.zeros((3, 4))
    for j in free:
        for sign in (1.0, -1.0):
            moved = mean.copy()
            moved[j] += sign * FD_STEP
            out = h(moved)
            if out is not None:
                jac[:, j] = sign * _difference(out, h0) / FD_STEP
                break
        else:
            raise ArithmeticError('the contacts played change under a small step')
    return jac


def _pinned(mean, j, value):
    """Return ``mean`` with its entry ``j`` set to ``value``."""
    out = np.array(mean, dtype=float)
    out[j] = value
    return out


@dataclass(frozen=True)
class _Regime:
    """A contact's regime: the free parameters, μ held (stuck) and its prior, r*."""

    free: tuple
    held: int                 #: index of the μ held at the top of its range (stuck), or None
    log_prior: float
    threshold: float          #: ln r*, the stick threshold (None: not located)
    capped: int = None        #: index of the μ kept below r* (slipped), or None


@dataclass(frozen=True)
class _Fit:
    """A regime's posterior, its innovation at the posterior, d² and log-evidence."""

    regime: _Regime
    mean: np.ndarray
    cov: np.ndarray
    jac: np.ndarray
    innovation: np.ndarray
    d2: float
    evidence: float


def _fit(shot, z, prior, prior_cov, r, regime, box, iterations):
    """
    Gauss–Newton on the regime's posterior (the iterated EKF): its :class:`_Fit`, or None.

    ν = z − h(m) − J (m_prior − m) and S = J P Jᵀ + R at the final iterate; d² = νᵀ S⁻¹ ν.
    A stuck μ is predicted at the top of its range and keeps its prior; a slipped one is
    kept below r*.
    """
    def h(mean):
        return _predict(shot, mean if regime.held is None else
                        _pinned(mean, regime.held, LOG_RANGES[1][regime.held]))
    high = box[1].copy()
    if regime.capped is not None:
        high[regime.capped] = min(high[regime.capped], regime.threshold - SLIP_MARGIN)
    mean = np.clip(prior, box[0], high)
    for k in range(iterations + 1):
        h0 = h(mean)
        if h0 is None:
            return None
        jac = _jacobian(h, mean, h0, regime.free)
        nu = _difference(z, h0) - jac @ (prior - mean)
        s = jac @ prior_cov @ jac.T + r
        gain = prior_cov @ jac.T @ np.linalg.inv(s)
        if k == iterations:
            break
        mean = np.clip(prior + gain @ nu, box[0], high)
    cov = (np.eye(4) - gain @ jac) @ prior_cov
    d2 = float(nu @ np.linalg.solve(s, nu))
    evidence = regime.log_prior - 0.5 * d2 - 0.5 * np.linalg.slogdet(s)[1]
    return _Fit(regime, mean, 0.5 * (cov + cov.T), jac, nu, d2, evidence)
