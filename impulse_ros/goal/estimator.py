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

from dataclasses import dataclass, replace
import math

import numpy as np

from ..mechanics import ErrorModel, Striker, wrap_angle
from ..mechanics.shapes import strike_outcome

__all__ = ['ModelEstimate', 'Observation', 'TableEstimator', 'observe_slide']

NAMES = ('surface.friction', 'striker.restitution', 'striker.friction')
#: d ln(gain)/dθ of a sticking strike, gain = (1 + e)² / μ (rest distance per striker speed²)
GAIN_SENSITIVITY = np.array([-1.0, 2.0, 0.0])
PROGRESS_RANGE = (0.05, 0.9)   #: slide progress used for the duration fit (the ends are flat)
MAX_YAW_STEP = 0.25 * math.pi  #: [rad] largest yaw change between samples that counts turns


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

    def as_values(self):
        """Diagnostic key → value, with ``_sigma`` twins."""
        values = (self.friction, self.restitution, self.striker_friction)
        sigmas = (self.friction_sigma, self.restitution_sigma, self.striker_friction_sigma)
        out = {}
        for name, value, sigma in zip(NAMES, values, sigmas):
            out[name], out[name + '_sigma'] = value, sigma
        out['updates'] = self.updates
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
    """

    def __init__(self, friction, restitution, striker_friction, prior_sigma=0.3,
                 process_sigma=0.003, model_floor=0.002):
        self.learn_striker_friction = striker_friction > 0.0
        self.mean = _pack(friction, restitution, striker_friction)
        self.cov = np.eye(3) * prior_sigma ** 2
        self.process_sigma, self.model_floor = process_sigma, model_floor
        self.updates = 0

    # -- state -----------------------------------------------------------------
    def values(self, mean=None):
        """(μ, e, μ_s) of a log-parameter vector (default: the estimate)."""
        m = self.mean if mean is None else mean
        e = min(max(math.expm1(m[1]), 0.0), 1.0)
        return math.exp(m[0]), e, math.exp(m[2]) if self.learn_striker_friction else 0.0

    def estimate(self) -> ModelEstimate:
        """Return the current values and their standard deviations."""
        mu, e, mu_s = self.values()
        sd = np.sqrt(np.diag(self.cov))
        return ModelEstimate(mu, e, mu_s, mu * sd[0], (1.0 + e) * sd[1],
                             mu_s * sd[2] if self.learn_striker_friction else 0.0, self.updates)

    def to_dict(self):
        """JSON-ready state (for the calibration file)."""
        return {'mean': self.mean.tolist(), 'covariance': self.cov.tolist(),
                'updates': self.updates, 'names': list(NAMES)}

    def load_dict(self, data):
        """Restore :meth:`to_dict` output; ValueError when it does not describe a valid state."""
        mean = np.asarray(data['mean'], dtype=float)
        cov = np.asarray(data['covariance'], dtype=float)
        if mean.shape != (3,) or cov.shape != (3, 3) or not np.all(np.isfinite(mean)):
            raise ValueError('calibration state must have a 3-vector mean and a 3×3 covariance')
        if not np.all(np.isfinite(cov)) or np.any(np.linalg.eigvalsh(0.5 * (cov + cov.T)) <= 0):
            raise ValueError('calibration covariance must be finite and positive definite')
        if list(data.get('names', NAMES)) != list(NAMES):
            raise ValueError(f'calibration parameters must be {list(NAMES)}')
        self.mean, self.cov = mean, 0.5 * (cov + cov.T)
        self.updates = int(data.get('updates', 0))

    # -- what the planner uses ---------------------------------------------------
    def surface_friction(self):
        """μ to plan with."""
        return self.values()[0]

    def striker(self, max_speed):
        """
        Return the striker to plan with: the estimated e and μ_s.

        μ_s shows only in slipping strikes; while the planner's strikes stick
        it stays at its configured value, which is what the cone is planned with.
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
        sigma_gain = math.sqrt(max(float(GAIN_SENSITIVITY @ self.cov @ GAIN_SENSITIVITY), 0.0))
        _, _, mu_s = self.values()
        slope = mu_s / (1.0 + mu_s * mu_s)
        sigma_dir = slope * math.sqrt(self.cov[1, 1])
        if base.distribution == 'normal':   # the model's values are σ already
            sigmas = 1.0
        spread = min(math.hypot(base.friction_spread, sigmas * sigma_gain), 0.9)
        direction = min(math.hypot(base.direction_error, sigmas * sigma_dir), 1.0)
        return replace(base, friction_spread=spread, direction_error=direction)

    # -- learning ------------------------------------------------------------------
    def predict(self, obj, mean, start, strike, max_speed):
        """
        h(θ): (x_f, θ_f, heading, t_f) of ``strike`` from ``start`` for parameters ``mean``.

        Either kind of object: for a non-symmetric one the heading is that of the
        displacement (its path curves) and the impact is the general Routh one.
        """
        mu, e, mu_s = self.values(mean)
        return np.array(strike_outcome(obj.with_friction(mu), Striker(mu_s, e, max_speed), start,
                                       strike, 0.05 * obj.radius))

    def _jacobian(self, obj, mean, start, strike, max_speed, h0, step=1e-6):
        jac = np.zeros((4, 3))
        for j in range(3 if self.learn_striker_friction else 2):
            shifted = mean.copy()
            shifted[j] += step
            dh = self.predict(obj, shifted, start, strike, max_speed) - h0
            dh[2] = wrap_angle(dh[2])
            jac[:, j] = dh / step
        return jac

    def _noise(self, obs: Observation, base: ErrorModel, radius):
        """
        Measurement standard deviations of (x_f, θ_f, heading, t_f).

        The tracker's error of the start and rest poses; the start pose's error
        also moves the contact point on the real rim by ~σ, which turns the
        impulse by ~σ/R and changes the spin in proportion; the configured
        per-strike errors (uniform, so half-width/√3); and the model floor.
        """
        d = max(obs.distance, 1e-9)
        k = self.model_floor
        spread = math.hypot(2.0 * base.speed_error, base.friction_spread) / math.sqrt(3.0)
        turn = obs.position_sigma / radius          # impulse direction error from the contact
        return np.array([
            math.hypot(math.sqrt(2.0) * obs.position_sigma, (k + spread) * d),
            math.hypot(math.sqrt(2.0) * obs.angle_sigma,
                       (k + spread + turn) * abs(obs.rotation) + 1e-3),
            math.hypot(math.sqrt(2.0) * obs.position_sigma / d, turn,
                       base.direction_error / math.sqrt(3.0) + k),
            math.hypot(obs.duration_sigma, (k + spread) * obs.duration),
        ])

    def update(self, obj, start, strike, obs: Observation, max_speed,
               base: ErrorModel = ErrorModel(), iterations=4):
        """
        Fold one completed strike into the estimate; False when it was not informative.

        ``obj`` is the planner's object (its μ is replaced by the estimate's),
        ``start`` the pose the strike was planned from, ``strike`` what was
        commanded.  Rows not observed (NaN) are left out, and so is the
        heading of a slide too short to have one.
        """
        z = np.array([obs.distance, obs.rotation, obs.heading, obs.duration])
        sd = self._noise(obs, base, obj.radius)
        rows = np.isfinite(z) & np.isfinite(sd)
        if obs.distance < 20.0 * max(obs.position_sigma, 1e-6):
            rows[2] = False
        if not rows.any():
            return False
        prior_mean = self.mean
        prior_cov = self.cov + np.eye(3) * self.process_sigma ** 2
        if not self.learn_striker_friction:
            prior_cov[2, :] = prior_cov[:, 2] = 0.0
            prior_cov[2, 2] = 1e-12
        noise = np.diag(sd[rows] ** 2)
        mean = prior_mean.copy()
        try:
            for _ in range(iterations):
                h = self.predict(obj, mean, start, strike, max_speed)
                jac = self._jacobian(obj, mean, start, strike, max_speed, h)[rows]
                innovation = z - h
                innovation[2] = wrap_angle(innovation[2])
                if not obs.turns_resolved:      # whole turns unseen: the nearest branch
                    innovation[1] = wrap_angle(innovation[1])
                innovation = innovation[rows] - jac @ (prior_mean - mean)
                gain = prior_cov @ jac.T @ np.linalg.inv(jac @ prior_cov @ jac.T + noise)
                mean = prior_mean + gain @ innovation
                mean[1] = min(max(mean[1], 0.0), math.log(2.0))   # 0 ≤ e ≤ 1
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return False   # e.g. the learnt model would miss the rim: keep the estimate
        if not np.all(np.isfinite(mean)):
            return False
        self.mean = mean
        self.cov = (np.eye(3) - gain @ jac) @ prior_cov
        self.cov = 0.5 * (self.cov + self.cov.T)
        self.updates += 1
        return True
