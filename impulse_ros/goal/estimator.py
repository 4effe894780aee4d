"""
Learning the table: surface friction μ, striker restitution e and striker friction μ_s.

Nobody knows μ, e or μ_s of a real table and striker.  Every completed strike
is an experiment: the planner knows what it commanded (contact point and
striker velocity) and from where, and sees where the object came to rest and
how long it slid.  With θ = (ln μ, ln(1 + e), ln μ_s) the forward models
(§4 impact, §3 slide) predict

    h(θ) = (x_f, θ_f, heading, t_f)

and an iterated extended Kalman filter (Gauss–Newton on the posterior,
log-normal prior) updates θ and its covariance P from each observation.  The
rest distance alone fixes the gain ≈ (1 + e)²/μ of a sticking strike (x_f
scales as λ0²/μ, λ0 ∝ 1 + e along the normal); the duration, which scales as
λ0/μ, separates μ from e; the heading of a sticking strike depends on e, and
μ_s shows only in slipping strikes (P_t = μ_s P_n).  Directions the data do
not determine keep their prior uncertainty, so P says what is known.

The slide's duration is read from the whole observed path, not its noisy
ends: each sample's progress q = s/x_f along the slide is mapped through the
predicted normalised path to a normalised time τ(q), and the line
``t = t0 + t_f τ`` fitted through them gives t_f; the offset t0 absorbs the
tracker's latency.
"""
from __future__ import annotations

from collections import Counter
import copy
from dataclasses import dataclass, replace
import math

import numpy as np
from scipy.stats import chi2, norm

from .contacts import ContactEstimate, ContactEstimator, ShotNoise
from .learning import (GATE_PROBABILITY, Rejection, same_outcome, stick_threshold,
                       truncated_normal, widen_covariance)
from ..mechanics import ErrorModel, Pose2D, Striker, wrap_angle
from ..mechanics.shapes import strike_outcome

__all__ = ['ModelEstimate', 'Observation', 'Rejection', 'TableEstimator', 'observe_slide',
           'RANGES', 'truncated_normal']

NAMES = ('surface.friction', 'striker.restitution', 'striker.friction')
#: the declared ranges of (μ, e, μ_s): no estimate leaves them
RANGES = ((1e-3, 5.0), (0.0, 1.0), (0.0, 5.0))
MIN_LOG_SIGMA = 1e-3       #: smallest σ of ln μ, ln(1 + e) a calibration file may claim
MAX_UPDATES = 10 ** 9      #: largest update count a calibration file may claim
DECISIVE = 100.0           #: Bayes factor of a stick over a slip that sets the μ_s floor
TRUST = 5.0                #: prior σ an iterate may move: beyond, the gate refuses anyway
#: the declared ranges as bounds of (ln μ, ln(1 + e), ln μ_s)
LOG_RANGES = (np.array([math.log(RANGES[0][0]), 0.0, math.log(1e-9)]),
              np.array([math.log(RANGES[0][1]), math.log(2.0), math.log(RANGES[2][1])]))
SLIP_MARGIN = 0.02         #: a slip's ln μ_s is linearised this far below its threshold
#: d ln(gain)/dθ of a sticking strike, gain = (1 + e)² / μ (rest distance per striker speed²)
GAIN_SENSITIVITY = np.array([-1.0, 2.0, 0.0])
PROGRESS_RANGE = (0.05, 0.9)   #: slide progress used for the duration fit (the ends are flat)
MAX_YAW_STEP = 0.25 * math.pi  #: [rad] largest yaw change between samples that counts turns
#: relative error of a slide's duration read off unstamped poses timed on arrival (a busy
#: process, transport jitter): 2 % of 0.5 s, a few samples at 200 Hz
TIMING_FLOOR = 0.02
KNOWN_GAIN = 0.02          #: σ of ln((1 + e)²/μ) below which the surface and striker are known
KNOWN_RESTITUTION = 0.02   #: σ of the cushions' e below which they are known


@dataclass(frozen=True)
class Observation:
    """What one strike did, as seen by the tracker (NaN where not observed)."""

    distance: float           #: [m] rest distance from the start position
    rotation: float           #: [rad] rotation, unwrapped along the slide
    heading: float            #: [rad] direction of the displacement (world)
    duration: float           #: [s] slide duration (physical), NaN if not observed
    position_sigma: float     #: [m] standard error of start and rest positions, per axis
    angle_sigma: float        #: [rad] standard error of start and rest yaw
    duration_sigma: float     #: [s]
    #: whether the track was dense enough to count whole turns (else the rotation is known
    #: modulo 2π only, and is compared on the branch nearest the prediction)
    turns_resolved: bool = True


@dataclass(frozen=True)
class ModelEstimate:
    """Estimated table parameters with standard deviations (in their own units)."""

    friction: float
    restitution: float
    striker_friction: float
    friction_sigma: float
    restitution_sigma: float
    striker_friction_sigma: float
    updates: int
    rejected: tuple = ()      #: (reason, count) pairs of observations not learnt from
    #: the contacts' estimate (:mod:`.contacts`), once the table has cushions or neighbours
    contacts: ContactEstimate = None

    def as_values(self):
        """
        Diagnostic key → value, with ``_sigma`` twins and ``rejected_<reason>`` counts.

        With the contacts', named as their parameters (``table.restitution``, …).
        """
        values = (self.friction, self.restitution, self.striker_friction)
        sigmas = (self.friction_sigma, self.restitution_sigma, self.striker_friction_sigma)
        out = {}
        for name, value, sigma in zip(NAMES, values, sigmas):
            out[name], out[name + '_sigma'] = value, sigma
        out['updates'] = self.updates
        out['rejected'] = sum(n for _, n in self.rejected)
        out.update((f'rejected_{reason}', n) for reason, n in self.rejected)
        if self.contacts is not None:
            out.update(self.contacts.as_values())
        return out


def _pack(friction, restitution, striker_friction):
    return np.array([math.log(friction), math.log1p(restitution),
                     math.log(max(striker_friction, 1e-9))])


def observe_slide(track, start, rest, predicted):
    """
    Build the :class:`Observation` of one slide from tracker samples.

    ``track``: rows (t [s] of physical time, as the :class:`RestDetector`
    keeps them, x, y, θ unwrapped) from the strike to rest; ``start``,
    ``rest``: :class:`RestEstimate` before and after; ``predicted``: the
    mechanics' :class:`Trajectory` of the planned slide, whose normalised
    shape maps progress to time.
    """
    p0, p1 = start.pose, rest.pose
    dx, dy = p1.x - p0.x, p1.y - p0.y
    distance = math.hypot(dx, dy)
    rows = np.asarray(track, dtype=float).reshape(-1, 4)
    rotation = p1.theta - p0.theta
    # The track's unwrapped yaw tells the branch the object actually turned, if it sampled
    # the turn densely enough: no observed step near a quarter turn, and a sample in motion
    # (yaw away from both ends) per MAX_YAW_STEP of the predicted turn, since a sparse track
    # aliases a big step into a small one.
    resolved = False
    if len(rows) >= 2:
        steps = np.abs(np.diff(np.concatenate([[p0.theta], rows[:, 3]])))
        off = max(5.0 * (rest.angle_noise or 0.0), 1e-3)
        wrap = np.vectorize(wrap_angle)
        moving = int(np.sum((np.abs(wrap(rows[:, 3] - p0.theta)) > off)
                            & (np.abs(wrap(rows[:, 3] - p1.theta)) > off)))
        resolved = (float(np.max(steps)) < MAX_YAW_STEP
                    and moving >= abs(float(predicted.theta[-1])) / MAX_YAW_STEP)
    if len(rows):
        rotation = rows[-1, 3] - p0.theta
        rotation += 2.0 * math.pi * round((p1.theta - p0.theta - rotation) / (2.0 * math.pi))
    pos_sigma = math.hypot(start.position_sigma, rest.position_sigma)
    ang_sigma = math.hypot(start.angle_sigma, rest.angle_sigma)
    duration, duration_sigma = _fit_duration(rows, p0, dx, dy, distance, rotation, predicted,
                                             rest.position_noise, rest.angle_noise, resolved)
    return Observation(distance, rotation, math.atan2(dy, dx), duration, pos_sigma, ang_sigma,
                       duration_sigma, resolved)


def _fit_duration(rows, p0, dx, dy, distance, rotation, predicted, pos_noise, ang_noise,
                  resolved):
    """
    Slide duration [s] and its standard error from the progress of the samples.

    Progress along the displacement and progress of the rotation (when the track counted
    its turns) are each fitted; with both, their weighted mean, and a standard error no
    smaller than half their difference: how far the predicted shape of the path can be
    trusted (a curved planar slide's progress along its chord is not exactly the model's).
    """
    t_end = float(predicted.t[-1])
    if len(rows) < 4 or t_end <= 0.0:
        return math.nan, math.nan
    fits = []
    if distance > 40.0 * pos_noise and predicted.x[-1] > 0.0:
        q = ((rows[:, 1] - p0.x) * dx + (rows[:, 2] - p0.y) * dy) / (distance * distance)
        fits.append(_progress_fit(rows[:, 0], q, predicted.x / predicted.x[-1], predicted))
    if resolved and abs(rotation) > 40.0 * ang_noise and predicted.theta[-1] != 0.0:
        q = (rows[:, 3] - p0.theta) / rotation
        fits.append(_progress_fit(rows[:, 0], q, predicted.theta / predicted.theta[-1],
                                  predicted))
    fits = [f for f in fits if f is not None]
    if not fits:
        return math.nan, math.nan
    if len(fits) == 1:
        return fits[0]
    (t1, s1), (t2, s2) = fits
    w1, w2 = 1.0 / (s1 * s1), 1.0 / (s2 * s2)
    mean = (w1 * t1 + w2 * t2) / (w1 + w2)
    return mean, max(math.sqrt(1.0 / (w1 + w2)), 0.5 * abs(t1 - t2))


def _progress_fit(t, q, shape, predicted):
    """Fit t = t0 + t_f τ(q) through the samples in PROGRESS_RANGE: (t_f, σ) or None."""
    keep = (q > PROGRESS_RANGE[0]) & (q < PROGRESS_RANGE[1])
    if keep.sum() < 3:
        return None
    tau = np.interp(q[keep], shape, predicted.t / float(predicted.t[-1]))
    t = t[keep]
    design = np.stack([np.ones_like(tau), tau], axis=1)
    coef, *_ = np.linalg.lstsq(design, t, rcond=None)
    resid = t - design @ coef
    dof = max(len(t) - 2, 1)
    cov = np.linalg.pinv(design.T @ design) * max(float(resid @ resid) / dof, 1e-12)
    return float(coef[1]), float(math.sqrt(cov[1, 1]))


class TableEstimator:
    """
    Iterated-EKF estimate of (ln μ, ln(1 + e), ln μ_s) from completed strikes.

    ``prior_sigma`` is the prior standard deviation of each log parameter
    (0.3 ≈ ±30 %); ``process_sigma`` lets the estimate follow a slowly
    changing table.  ``model_floor`` is the relative scatter of a strike that
    no parameter explains (the striker's own repeatability).

    Only what the models can explain is learnt (:meth:`update`): an observation
    whose innovation lies beyond the χ² gate (``GATE_PROBABILITY``) moves no
    estimate; it widens the covariance just enough to make it plausible, so a
    changed table shows in σ first and the next strikes move the estimate
    (covariance matching, Mehra 1972), while one that no parameter change could
    explain is rejected outright.  Estimates never leave ``RANGES``.  A strike
    that sticks says only that μ_s is above its stick threshold r*: that is kept
    as a floor (the posterior of ln μ_s is the Gaussian truncated there), never
    as a measurement; slipping strikes measure μ_s.  Rejections are counted by
    reason in ``rejected``.
    """

    def __init__(self, friction, restitution, striker_friction, prior_sigma=0.3,
                 process_sigma=0.003, model_floor=0.002):
        self.learn_striker_friction = striker_friction > 0.0
        self.mean = _pack(friction, restitution, striker_friction)
        self.cov = np.eye(3) * prior_sigma ** 2
        self.prior_sigma = prior_sigma
        self.process_sigma, self.model_floor = process_sigma, model_floor
        self.updates = 0
        self.stick_floor = 0.0          #: μ_s is at least this (the largest r* that stuck)
        self.rejected = Counter()       #: Rejection.value → observations refused
        self.suspect = False            #: the last observation was beyond the gate
        #: the cushions' and the objects' e and μ (:meth:`know_contacts`), None in free space
        self.contacts = None
        #: counts the changes of the state: a learning made on a :meth:`snapshot` is stale
        #: once the state has changed since
        self.revision = 0

    # -- state -----------------------------------------------------------------
    def values(self, mean=None):
        """(μ, e, μ_s) of a log-parameter vector (default: the estimate, μ_s above its floor)."""
        m = self.mean if mean is None else mean
        e = min(max(math.expm1(m[1]), 0.0), 1.0)
        if not self.learn_striker_friction:
            return math.exp(m[0]), e, 0.0
        log_mu_s = self._striker_friction_log()[0] if mean is None else m[2]
        return math.exp(m[0]), e, math.exp(log_mu_s)

    def _striker_friction_log(self):
        """Mean and σ of ln μ_s: the Gaussian state truncated below at the stick floor."""
        m, s = float(self.mean[2]), math.sqrt(max(float(self.cov[2, 2]), 0.0))
        if self.stick_floor <= 0.0 or s <= 0.0:
            return m, s
        return truncated_normal(m, s, math.log(self.stick_floor))

    def estimate(self) -> ModelEstimate:
        """Return the current values and their standard deviations."""
        mu, e, mu_s = self.values()
        sd = np.sqrt(np.diag(self.cov))
        return ModelEstimate(mu, e, mu_s, mu * sd[0], (1.0 + e) * sd[1],
                             mu_s * self._striker_friction_log()[1]
                             if self.learn_striker_friction else 0.0,
                             self.updates, tuple(sorted(self.rejected.items())),
                             None if self.contacts is None else self.contacts.estimate())

    def to_dict(self):
        """JSON-ready state (for the calibration file)."""
        data = {'mean': self.mean.tolist(), 'covariance': self.cov.tolist(),
                'updates': self.updates, 'names': list(NAMES),
                'striker_friction_floor': self.stick_floor}
        if self.contacts is not None:
            data['contacts'] = self.contacts.to_dict()
        return data

    def load_dict(self, data):
        """
        Restore :meth:`to_dict` output, value by value; ValueError naming what is wrong.

        Every value must be finite, the parameters inside ``RANGES``, each σ at
        least ``MIN_LOG_SIGMA`` (a file cannot claim more certainty than strikes give)
        and the covariance positive definite; nothing changes unless all of it holds.
        """
        mean, cov = _state_arrays(data)
        if list(data.get('names', NAMES)) != list(NAMES):
            raise ValueError(f'calibration parameters must be {list(NAMES)}')
        values = (math.exp(mean[0]), math.expm1(mean[1]),
                  math.exp(mean[2]) if self.learn_striker_friction else 0.0)
        for name, value, (low, high) in zip(NAMES, values, RANGES):
            if not low - 1e-12 <= value <= high + 1e-12:
                raise ValueError(f'calibration {name} {value:.6g} is outside [{low:g}, {high:g}]')
        updates = data.get('updates', 0)
        if (isinstance(updates, bool) or not isinstance(updates, (int, float))
                or not 0 <= updates <= MAX_UPDATES or updates != int(updates)):
            raise ValueError(f'calibration updates must be a whole number 0–{MAX_UPDATES}; '
                             f'got {updates!r}')
        floor = data.get('striker_friction_floor', 0.0)
        if not isinstance(floor, (int, float)) or not 0.0 <= floor <= RANGES[2][1]:
            raise ValueError(f'calibration striker_friction_floor must be in [0, '
                             f'{RANGES[2][1]:g}]; got {floor!r}')
        contacts = None
        if 'contacts' in data:
            contacts = ContactEstimator()
            contacts.load_dict(data['contacts'])
        self.mean, self.cov = mean, cov
        self.updates, self.stick_floor = int(updates), float(floor)
        self.revision += 1
        if contacts is not None:
            if self.contacts is not None:
                contacts.configured = self.contacts.configured
            self.contacts = contacts

    def snapshot(self):
        """Return an independent copy of the state, to learn on elsewhere (:meth:`adopt`)."""
        return copy.deepcopy(self)

    def adopt(self, learnt):
        """Take the whole state of ``learnt``, a :meth:`snapshot` that has learnt since."""
        self.__dict__.update(learnt.__dict__)   # ``learnt`` is not used after

    # -- what the planner uses ---------------------------------------------------
    def surface_friction(self):
        """μ to plan with."""
        return self.values()[0]

    def striker(self, max_speed):
        """
        Return the striker to plan with: the estimated e and μ_s.

        μ_s shows only in slipping strikes; while the planner's strikes stick
        it rises only as far as their stick thresholds say it must be.
        """
        _, e, mu_s = self.values()
        return Striker(mu_s, e, max_speed)

    def error_model(self, base: ErrorModel, sigmas=2.0) -> ErrorModel:
        """
        Widen ``base`` (the configured per-strike errors) by what is not yet known.

        The rest pose scales with the gain (1 + e)²/μ, whose log has variance
        gᵀPg; its ±``sigmas``·σ widen the friction spread.  A sticking strike's
        direction moves by sin δ cos δ · d ln(1 + e) ≤ μ_s/(1 + μ_s²) · σ_e;
        ±``sigmas``·σ widen the direction error.  Independent errors add in
        quadrature.  Under a ``normal`` base the values are standard deviations,
        and so are the widenings.
        """
        sigma_gain = self._gain_sigma()
        _, _, mu_s = self.values()
        slope = mu_s / (1.0 + mu_s * mu_s)
        sigma_dir = slope * math.sqrt(self.cov[1, 1])
        if base.distribution == 'normal':   # the model's values are σ already
            sigmas = 1.0
        spread = min(math.hypot(base.friction_spread, sigmas * sigma_gain), 0.9)
        direction = min(math.hypot(base.direction_error, sigmas * sigma_dir), 1.0)
        return replace(base, friction_spread=spread, direction_error=direction)

    def know_contacts(self, world):
        """
        Take the configured contacts of ``world`` as the prior (kept once shots taught them).

        Free space (no table, no neighbours) has none to learn.
        """
        if world.table is None and not world.neighbours:
            return
        cushion = ((world.table.restitution, world.table.friction) if world.table is not None
                   else (0.8, 0.2))
        objects = (world.restitution, world.friction)
        self.revision += 1
        if self.contacts is None:
            self.contacts = ContactEstimator(cushion, objects)
        else:
            self.contacts.prior(cushion, objects)

    def explores_cushions(self):
        """
        Whether bank shots should be preferred, to learn the cushions from them.

        Once the surface and the striker are known (σ of the gain's log at most
        ``KNOWN_GAIN``: a shot's rest then says what its cushion did) while the cushions'
        restitution is not (σ above ``KNOWN_RESTITUTION``).  Before, free slides teach more.
        """
        if self.contacts is None:
            return False
        return self._gain_sigma() <= KNOWN_GAIN and self.contacts.sigmas()[0] > KNOWN_RESTITUTION

    def _gain_sigma(self):
        """Return σ of ln((1 + e)²/μ), the gain of a sticking strike, under the estimate."""
        return math.sqrt(max(float(GAIN_SENSITIVITY @ self.cov @ GAIN_SENSITIVITY), 0.0))

    def planning_world(self, world, sigmas=2.0):
        """Return ``world`` with the learnt contacts, ± ``sigmas`` σ as its contact errors."""
        return world if self.contacts is None else self.contacts.world(world, sigmas)

    # -- learning ------------------------------------------------------------------
    def shot_noise(self, base: ErrorModel, start, rest) -> ShotNoise:
        """
        Return what moves a shot's rest besides its contacts: tracker, table, per-strike.

        ``start``, ``rest`` the :class:`RestEstimate` of the struck body before and of the
        target after; the surface μ, striker e and μ_s by the estimate's σ with the
        configured per-strike errors (uniform half-widths over √3, or σ under ``normal``).
        """
        scale = 1.0 if base.distribution == 'normal' else 1.0 / math.sqrt(3.0)
        friction = math.hypot(math.sqrt(max(float(self.cov[0, 0]), 0.0)),
                              scale * base.friction_spread)
        mu_s = self._striker_friction_log()[1] if self.learn_striker_friction else 0.0
        return ShotNoise(start.position_sigma, start.angle_sigma, rest.position_sigma,
                         rest.angle_sigma, friction, math.sqrt(max(float(self.cov[1, 1]), 0.0)),
                         mu_s, scale * base.speed_error, scale * base.direction_error)

    def learn_shot(self, shot, start, rest, base: ErrorModel = ErrorModel()):
        """
        Fold a completed bank shot or carom into the contacts; None when learnt, else why not.

        Only once the surface and the striker are known (σ of the gain's log at most
        ``KNOWN_GAIN``, as :meth:`explores_cushions` asks); before, the shot is refused as
        confounded.

        ``shot`` a :class:`~.contacts.ShotRecord`; ``start`` and ``rest`` as
        :meth:`shot_noise` takes them.
        """
        if self.contacts is None:
            return Rejection.UNINFORMATIVE
        self.revision += 1
        if self._gain_sigma() > KNOWN_GAIN:
            # Its rest moves with μ, e and μ_s as much as with the contacts: learnt before those
            # are known, their errors are taken for the contacts' (a cushion's e by 0.2, at a σ
            # of 0.005, after a first shot on an unknown table).
            return self.contacts.reject(Rejection.CONFOUNDED)
        return self.contacts.update(shot, rest.pose, self.shot_noise(base, start, rest))

    def predict(self, obj, mean, start, strike, max_speed):
        """
        h(θ): (x_f, θ_f, heading, t_f) of ``strike`` from ``start`` for parameters ``mean``.

        Either kind of object: for a non-symmetric one the heading is that of the
        displacement (its path curves) and the impact is the general Routh one.
        """
        mu, e, mu_s = self.values(mean)
        return np.array(strike_outcome(obj.with_friction(mu), Striker(mu_s, e, max_speed), start,
                                       strike, 0.05 * obj.radius))

    def _jacobian(self, model, mean, h0, free, step=1e-6):
        jac = np.zeros((4, 3))
        for j in free:
            shifted = mean.copy()
            shifted[j] += step
            dh = model(shifted) - h0
            dh[2] = wrap_angle(dh[2])
            jac[:, j] = dh / step
        return jac

    def _noise(self, obs: Observation, base: ErrorModel):
        """
        Measurement standard deviations of (x_f, θ_f, heading, t_f), start pose aside.

        The tracker's error of the start and rest poses, the configured per-strike
        errors (uniform, so half-width/√3), the model floor and, for the duration,
        ``TIMING_FLOOR`` (a pose is timed when it arrives).  What the start pose's
        own error does through the impact (the contact moves on the real boundary) is
        :meth:`_start_noise`.
        """
        d = max(obs.distance, 1e-9)
        k = self.model_floor
        spread = math.hypot(2.0 * base.speed_error, base.friction_spread) / math.sqrt(3.0)
        return np.array([
            math.hypot(math.sqrt(2.0) * obs.position_sigma, (k + spread) * d),
            math.hypot(math.sqrt(2.0) * obs.angle_sigma, (k + spread) * abs(obs.rotation) + 1e-3),
            math.hypot(math.sqrt(2.0) * obs.position_sigma / d,
                       base.direction_error / math.sqrt(3.0) + k),
            math.hypot(obs.duration_sigma, (k + spread) * obs.duration,
                       TIMING_FLOOR * obs.duration),
        ])

    def _start_noise(self, h, h0, start, obs):
        """
        Covariance of (x_f, θ_f, heading, t_f) from the error of the start pose.

        The strike was planned on a tracked pose: where the striker really meets the
        object (and so its lever arm, the spin, the heading) moves with that pose's
        error.  Linearised by moving the start by its σ along x, y and θ; a strike
        near the centre line of a box turns by a large share of its small rotation.
        """
        jac = np.zeros((4, 3))
        sigmas = (obs.position_sigma, obs.position_sigma, obs.angle_sigma)
        for j, sigma in enumerate(sigmas):
            if sigma <= 0.0:
                continue
            moved = [start.x, start.y, start.theta]
            moved[j] += sigma
            dh = h(Pose2D(*moved)) - h0
            dh[1:3] = [wrap_angle(dh[1]), wrap_angle(dh[2])]
            jac[:, j] = dh
        return jac @ jac.T

    def reject(self, reason: Rejection) -> Rejection:
        """Count an observation refused for ``reason``; return the reason."""
        self.rejected[reason.value] += 1
        self.revision += 1
        return reason

    def update(self, obj, start, strike, obs: Observation, max_speed,
               base: ErrorModel = ErrorModel(), iterations=4):
        """
        Fold one completed strike into the estimate; None when learnt, else the Rejection.

        ``obj`` is the planner's object (its μ is replaced by the estimate's),
        ``start`` the pose the strike was planned from, ``strike`` what was
        commanded.  Rows not observed (NaN) are left out, and so is the
        heading of a slide too short to have one.  The strike's regime (stuck or
        slipped on the striker) is chosen by the evidence of each (:meth:`_regimes`).
        """
        z = np.array([obs.distance, obs.rotation, obs.heading, obs.duration])
        sd = self._noise(obs, base)
        rows = np.isfinite(z) & np.isfinite(sd)
        if obs.distance < 20.0 * max(obs.position_sigma, 1e-6):
            rows[2] = False
        if not rows.any():
            return self.reject(Rejection.UNINFORMATIVE)
        try:
            at = self.values()
            mean = np.array([self.mean[0], self.mean[1], math.log(max(at[2], 1e-9))])

            def from_start(pose):
                return self.predict(obj, mean, pose, strike, max_speed)
            start_cov = self._start_noise(from_start, from_start(start), start, obs)
        except (ValueError, ArithmeticError, RuntimeError):
            return self.reject(Rejection.MODEL)
        noise = np.diag(sd ** 2) + start_cov
        prior_cov = self.cov + np.eye(3) * self.process_sigma ** 2
        reach = TRUST * np.sqrt(np.diag(prior_cov))
        problem = _Problem(z, rows, noise[np.ix_(rows, rows)], not obs.turns_resolved,
                           prior_cov, np.maximum(self.mean - reach, LOG_RANGES[0]),
                           np.minimum(self.mean + reach, LOG_RANGES[1]))
        if not self.learn_striker_friction:
            problem.cov[2, :] = problem.cov[:, 2] = 0.0
            problem.cov[2, 2] = 1e-12

        def model(mu_s_log):
            def h(mean):
                m = mean if mu_s_log is None else np.array([mean[0], mean[1], mu_s_log])
                return self.predict(obj, m, start, strike, max_speed)
            return h
        try:
            fits = [self._fit(problem, model(r.mu_s_log), r, iterations)
                    for r in self._regimes(model)]
        except (ValueError, ArithmeticError, RuntimeError, np.linalg.LinAlgError):
            return self.reject(Rejection.MODEL)   # e.g. the model would miss the rim
        fit = max(fits, key=lambda f: f.evidence)
        if fit.d2 > chi2.ppf(GATE_PROBABILITY, int(rows.sum())):
            return self.reject(self._widen(problem, fit))
        self.suspect = False
        edge = problem.edge(fit.mean, fit.regime)
        if edge is not None:   # the fit ran into its box: no plausible table explains it
            return self.reject(edge)
        self.mean, self.cov = fit.mean, fit.cov
        self.updates += 1
        self.revision += 1
        self._new_floor(fit, fits)
        return None

    def _regimes(self, model):
        """
        Return the strike's possible regimes on the striker, with prior log-probabilities.

        A strike sticks for μ_s ≥ r* (its outcome is then that of μ_s = ∞) and slips
        below.  Where it sticks even at the low end of what μ_s may be, there is one
        regime and μ_s is not observed; otherwise r* is found by bisection and both
        are weighed: stick with μ_s unobserved, slip with μ_s measured below r*.
        """
        if not self.learn_striker_friction:
            return [_Regime((0, 1), None, 0.0, None)]
        m, s = float(self.mean[2]), math.sqrt(float(self.cov[2, 2]))
        log_floor = math.log(self.stick_floor) if self.stick_floor > 0.0 else -math.inf
        low = max(m - 3.0 * s, log_floor)
        top = math.log(RANGES[2][1])
        stuck = model(top)(self.mean)
        if low >= top or same_outcome(model(low)(self.mean), stuck):
            return [_Regime((0, 1), top, 0.0, None)]
        threshold = stick_threshold(lambda lg: same_outcome(model(lg)(self.mean), stuck), low, top)
        # P(μ_s ≥ r* | μ_s ≥ floor) under the Gaussian state
        log_tail = norm.logsf(threshold, m, s) - norm.logsf(log_floor, m, s)
        regimes = [_Regime((0, 1, 2), None, math.log(-math.expm1(log_tail)) if log_tail < 0.0
                           else -math.inf, threshold)]
        if threshold < top:
            regimes.append(_Regime((0, 1), top, log_tail, threshold))
        return [r for r in regimes if r.log_prior > -math.inf]

    def _fit(self, problem, h, regime, iterations):
        """
        Gauss–Newton on the regime's posterior (the iterated EKF), and its gate statistic.

        The innovation linearised at the final iterate, ν = z − h(m) − J (m_prior − m)
        with S = J P Jᵀ + R, gives d² = νᵀ S⁻¹ ν: the posterior cost at its minimum,
        which a large prior uncertainty does not confuse with curvature of the model.
        """
        prior_mean, prior_cov = self.mean, problem.cov
        mean = problem.start_for(prior_mean, regime)
        for _ in range(iterations):
            h0 = h(mean)
            jac = self._jacobian(h, mean, h0, regime.free)[problem.rows]
            nu = problem.innovation(h0, jac, prior_mean - mean)
            s = jac @ prior_cov @ jac.T + problem.noise
            gain = prior_cov @ jac.T @ np.linalg.inv(s)
            mean = problem.clamp(prior_mean + gain @ nu, regime)
        if not np.all(np.isfinite(mean)):
            raise ArithmeticError('the update is not finite')
        h0 = h(mean)
        jac = self._jacobian(h, mean, h0, regime.free)[problem.rows]
        nu = problem.innovation(h0, jac, prior_mean - mean)
        s = jac @ prior_cov @ jac.T + problem.noise
        d2 = float(nu @ np.linalg.solve(s, nu))
        cov = (np.eye(3) - gain @ jac) @ prior_cov
        evidence = regime.log_prior - 0.5 * d2 - 0.5 * np.linalg.slogdet(s)[1]
        return _Fit(regime, jac, nu, d2, evidence, mean, 0.5 * (cov + cov.T))

    def _widen(self, problem, fit):
        """
        Widen the covariance so that ``fit``'s innovation is plausible; the Rejection.

        By :func:`~.learning.widen_covariance`: the first observation beyond the gate
        widens σ only as far as it needs to be possible, a second in a row as far as the
        table has changed (the next strike moves the estimate); one no change of the table
        explains is an outlier, and σ stays.
        """
        widened = widen_covariance(fit.jac, fit.innovation, problem.cov, problem.noise,
                                   fit.regime.free, self.suspect)
        if widened is None:
            return Rejection.INCONSISTENT
        self.suspect, self.cov = True, widened
        return Rejection.INNOVATION

    def _new_floor(self, fit, fits):
        """
        Raise the μ_s floor to the r* of a strike that stuck; end it on a slip far below.

        Only a decisive stick counts (a Bayes factor of ``DECISIVE`` over the slip): just
        below r* a slip's outcome differs from the stick's by less than the noise.
        """
        regime = fit.regime
        if regime.threshold is None:
            return
        if regime.mu_s_log is not None:   # stuck
            if all(f.evidence <= fit.evidence - math.log(DECISIVE) for f in fits if f is not fit):
                self.stick_floor = max(self.stick_floor, math.exp(regime.threshold))
        elif self.mean[2] + 3.0 * math.sqrt(self.cov[2, 2]) < math.log(max(self.stick_floor,
                                                                           1e-300)):
            self.stick_floor = 0.0   # the striker changed: the newer evidence wins


@dataclass(frozen=True)
class _Regime:
    """A strike's regime on the striker: the free parameters, μ_s held, prior, r*."""

    free: tuple
    mu_s_log: float           #: ln μ_s the prediction uses (stick: the top of the range)
    log_prior: float
    threshold: float          #: ln r*, the stick threshold (None: not located)


@dataclass(frozen=True)
class _Fit:
    """A regime's posterior, its innovation at the posterior, d² and log-evidence."""

    regime: _Regime
    jac: np.ndarray
    innovation: np.ndarray
    d2: float
    evidence: float
    mean: np.ndarray          #: the regime's posterior mean ...
    cov: np.ndarray           #: ... and covariance


@dataclass
class _Problem:
    """One observation: z, the rows observed, their noise, the wrap flag, the prior P."""

    z: np.ndarray
    rows: np.ndarray
    noise: np.ndarray
    wrap_rotation: bool
    cov: np.ndarray
    low: np.ndarray = None     #: the iterates' box: ``TRUST`` prior σ about the prior,
    high: np.ndarray = None    #: ... inside the declared ranges

    def innovation(self, h0, jac, offset):
        """Return z − h − J (m_prior − m) on the observed rows, angles on the nearest branch."""
        nu = self.z - h0
        nu[2] = wrap_angle(nu[2])
        if self.wrap_rotation:      # whole turns unseen: the nearest branch
            nu[1] = wrap_angle(nu[1])
        return nu[self.rows] - jac @ offset

    def start_for(self, mean, regime):
        """Return the linearisation point of a regime: the prior, a slip kept below its r*."""
        return self.clamp(mean.copy(), regime)

    def edge(self, mean, regime):
        """
        Return the Rejection of an iterate held at its box, or None.

        μ or μ_s at the end of its declared range: ``RANGE``; at ``TRUST`` prior σ from
        the prior: ``INCONSISTENT``.  (e may rest at 0 or 1: both are physical.)
        """
        for j in (0, 2):
            if j not in regime.free:
                continue
            for bound, declared in ((self.low[j], LOG_RANGES[0][j]),
                                    (self.high[j], LOG_RANGES[1][j])):
                if abs(mean[j] - bound) <= 1e-9:
                    return (Rejection.RANGE if abs(bound - declared) <= 1e-12
                            else Rejection.INCONSISTENT)
        return None

    def clamp(self, mean, regime):
        """
        Keep the iterate in its box (0 ≤ e ≤ 1 among it), a slip's μ_s below its r*.

        A Gauss–Newton step from a poor linearisation can leap far; beyond ``TRUST``
        prior σ the gate refuses the observation anyway, and a μ near its range's end
        makes a slide long (a barbell at μ 0.001 slides for seconds of compute).
        """
        np.clip(mean, self.low, self.high, out=mean)
        if regime.mu_s_log is None and regime.threshold is not None:
            mean[2] = min(mean[2], regime.threshold - SLIP_MARGIN)
        return mean


def _state_arrays(data):
    """Return the mean and covariance of a calibration state, checked finite, well posed."""
    try:
        mean = np.asarray(data['mean'], dtype=float)
        cov = np.asarray(data['covariance'], dtype=float)
    except (OverflowError, TypeError) as exc:
        raise ValueError(f'calibration state is not numeric ({exc})') from None
    if mean.shape != (3,) or cov.shape != (3, 3):
        raise ValueError('calibration state must have a 3-vector mean and a 3×3 covariance')
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))):
        raise ValueError('calibration state must be finite')
    if np.any(np.abs(mean) > 50.0):
        raise ValueError('calibration mean is far outside every parameter range')
    cov = 0.5 * (cov + cov.T)
    if np.any(np.diag(cov)[:2] < MIN_LOG_SIGMA ** 2) or np.any(np.diag(cov) > 100.0):
        raise ValueError(f'calibration σ must lie between {MIN_LOG_SIGMA:g} and 10 (log units)')
    if np.any(np.linalg.eigvalsh(cov) <= 0):
        raise ValueError('calibration covariance must be positive definite')
    return mean, cov
