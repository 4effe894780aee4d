"""
Rest detection and rest-pose estimation on a noisy, gappy pose stream.

A camera tracker reports the pose with noise (σ up to ~1 mm, 0.01 rad), drops
samples, adds latency and now and then reports a wrong pose (an outlier, e.g.
5 cm off).  Everything here is robust to outliers: a sample is an outlier when
it lies more than ``GATE_SIGMAS`` robust σ from a robust centre, and outliers
enter neither a mean nor a scale.

*Stop.*  Each window of recent samples is tested on its own: per axis (x, y, θ)
a repeated-median line and the MAD of its residuals pick the inliers, a least-squares
line through them gives the slope, and the window is still when no slope is
significant, ``|b| ≤ k·SE(b) + v_floor``, with SE from the larger of the
window's scatter and the learnt noise.  A slide decelerating at μg through the
window shows a slope ≥ ~13 SE (window wholly before the stop), so a sliding
object is not declared at rest; an outlier as the newest sample leaves the test
as it was.  The first still window starts a *still run*.

*Rest.*  Rest is declared once the still run has lasted ``settle`` [s].  The
run then takes each sample that lies within the gate of its mean (an inlier)
and counts the others as outliers; two outliers in a row *suspend* it
(``at_rest`` false: the object may be moving), an inlier resumes it with all
its samples.  Bound: after the true stop, rest is declared once a window
wholly after the stop holds ``min_samples`` inliers, plus ``settle``: at 1 mm /
0.01 rad noise, 20 % outliers, 30 % dropouts it was within 0.3 s at 200 Hz,
0.6 s at 50 Hz and 2 s at 10 Hz in every seeded stream tested (test_rest).
The rest pose is the mean of the run's inliers (from the first still window's
newest sample on, so the slide's last millimetres stay out), its standard error
the noise over √n.

*Restarts.*  A slide decelerates monotonically and, once stopped, never moves
again; a bump by hand does.  ``restarts`` counts, since the last reset, the
still runs (stops) that the stream left again: ``confirm`` outliers in a row
(more than outliers alone would give), a still window elsewhere while the run
is suspended, or a significant shift of the mean of the newest samples against
the older ones (a change-point test, χ² > ``SHIFT_CHI2`` and at least
``min_bump``), which finds bumps smaller than the gate.

*Noise.*  The tracker's noise is learnt from the inliers of still runs (their
scatter about the run's mean, pooled over runs), never from outliers.

After a strike, rest is declared only once motion *caused by that strike* has
been seen: enough consecutive samples farther than the noise from the
pre-strike pose that outliers alone would rarely give as many.  Samples queued
before the strike show the old pose and can never satisfy that.  Times are in
seconds of physical time (the caller converts a faster-than-real-time clock);
positions in metres, yaws in radians, unwrapped along the stream.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from ..mechanics import Pose2D
from ..mechanics.geometry import wrap

__all__ = ['RestDetector', 'RestEstimate']

MAD_TO_SIGMA = 1.4826      #: σ of a normal distribution per median absolute deviation
GATE_SIGMAS = 5.0          #: samples farther than this many σ from a robust centre are outliers
MOTION_SIGMAS = 6.0        #: displacement (in noise σ) that counts as motion
SHIFT_CHI2 = 36.0          #: χ² (3 axes) of a mean shift inside a still run that is a bump
STILL_RUN = 2000           #: still samples kept for the rest-pose mean
PRIOR_DOF = 200.0          #: degrees of freedom at most of the noise learnt from past runs
FALSE_MOTION = 1e-5        #: accepted chance that outliers alone look like motion ...
FALSE_LEAVE = 1e-6         #: ... or like leaving a still run (per sample)
OUTLIER_PRIOR = (1.0, 20.0)   #: (outliers, samples) assumed before any still run: 5 %


@dataclass(frozen=True)
class RestEstimate:
    """The estimated rest pose and what it rests on."""

    pose: Pose2D              #: mean of the still run's inliers (world frame; θ unwrapped)
    position_sigma: float     #: [m] standard error of the mean position, per axis
    angle_sigma: float        #: [rad] standard error of the mean yaw
    position_noise: float     #: [m] scatter of one sample per axis (the tracker's noise floor)
    angle_noise: float        #: [rad]
    samples: int              #: still samples averaged (inliers)
    since: float              #: [s] time of the first still sample
    last: float               #: [s] time of the newest still sample
    outliers: int = 0         #: samples of the run rejected as outliers
    restarts: int = 0         #: ``RestDetector.restarts`` when estimated


class _Run:
    """
    The inliers of one still run: prefix sums for the mean, the scatter and mean shifts.

    Coordinates are kept relative to the first sample, so sums of squares keep their digits.
    """

    def __init__(self, rows, origin=None):
        rows = np.asarray(rows, dtype=float).reshape(-1, 4)
        self.origin = rows[0, 1:].copy() if origin is None else np.array(origin, dtype=float)
        self.times = np.zeros(max(2 * len(rows), 64))
        self.prefix = np.zeros((len(self.times) + 1, 3))     # Σ q over the first i samples
        self.squares = np.zeros(3)
        self.n = 0
        self.outliers = 0
        for row in rows:
            self.add(row)

    def add(self, sample):
        """Append one inlier (t, x, y, θ)."""
        if self.n == len(self.times):
            self.times = np.concatenate([self.times, np.zeros(self.n)])
            self.prefix = np.concatenate([self.prefix, np.zeros((self.n, 3))])
        q = np.array(sample[1:], dtype=float) - self.origin
        self.times[self.n] = sample[0]
        self.prefix[self.n + 1] = self.prefix[self.n] + q
        self.squares += q * q
        self.n += 1

    @property
    def first(self):
        return float(self.times[0])

    @property
    def last(self):
        return float(self.times[self.n - 1])

    def mean(self):
        return self.origin + self.prefix[self.n] / self.n

    def variance(self):
        """Per-axis sample variance of the inliers (zeros below two samples)."""
        n = self.n
        if n < 2:
            return np.zeros(3)
        s = self.prefix[n]
        return np.maximum(self.squares - s * s / n, 0.0) / (n - 1)

    def rows(self, m=None):
        """Return the newest ``m`` samples (default: all) as (t, x, y, θ) rows."""
        m = self.n if m is None else m
        q = np.diff(self.prefix[self.n - m:self.n + 1], axis=0) + self.origin
        return np.column_stack([self.times[self.n - m:self.n], q])

    def cleaned(self, floors, tolerance):
        """
        Return this run without samples beyond GATE_SIGMAS MAD-σ of its median (or self).

        The gate that built the run used the learnt noise; this one relies on nothing
        but the run itself, so outliers let in by an inflated noise go out again.
        """
        rows = self.rows()
        dev = np.abs(rows[:, 1:] - np.median(rows[:, 1:], axis=0))
        scale = np.maximum(MAD_TO_SIGMA * np.median(dev, axis=0), floors)
        keep = np.all(dev <= GATE_SIGMAS * scale + tolerance, axis=1)
        if keep.all() or keep.sum() < 2:
            return self
        run = _Run(rows[keep], origin=self.origin)
        run.outliers = self.outliers + int((~keep).sum())
        return run

    def newest(self, m):
        """Return the run of the newest ``m`` samples."""
        return _Run(self.rows(m), origin=self.origin)

    def shift(self, scale, min_shift, smallest=3):
        """
        Largest mean-shift χ² between the newest m samples and the older ones, and its m.

        ``scale``: per-axis σ of one sample; ``min_shift``: per-axis shift that counts
        at all.  Splits m = 3, 4, 6, 8, ... (×√2) with at least ``smallest`` samples before.
        """
        n = self.n
        if n < 2 * smallest:
            return 0.0, 0
        m = _SPLITS[_SPLITS <= n - smallest]
        head = self.prefix[n - m]
        delta = (self.prefix[n] - head) / m[:, None] - head / (n - m)[:, None]
        chi2 = np.sum((delta / scale) ** 2, axis=1) / (1.0 / m + 1.0 / (n - m))
        chi2[~np.any(np.abs(delta) >= min_shift, axis=1)] = 0.0
        i = int(np.argmax(chi2))
        return float(chi2[i]), int(m[i])


def _splits(limit=4 * STILL_RUN):
    m, out = 3, []
    while m <= limit:
        out.append(m)
        m = max(m + 1, int(round(m * math.sqrt(2.0))))
    return np.array(out)


_SPLITS = _splits()


def _robust_line(t, q):
    """
    Per-axis robust line through (t, q): (intercept at t = 0, slope) by Siegel's repeated median.

    Half the points may be outliers (Theil–Sen breaks at 29 %, and a short window
    with 20 % outliers often holds a third).
    """
    dt = t[None, :] - t[:, None]
    with np.errstate(divide='ignore', invalid='ignore'):
        pair = (q[None, :, :] - q[:, None, :]) / dt[:, :, None]
    pair[dt == 0.0] = np.nan
    slope = np.median(nanmedian_rows(pair), axis=0)
    return np.median(q - np.outer(t, slope), axis=0), slope


def nanmedian_rows(a):
    """``np.nanmedian(a, axis=1)`` of an (n, n, k) array, without its masked-array slow path."""
    ordered = np.sort(a, axis=1)                  # NaNs sort last
    count = np.sum(~np.isnan(a), axis=1, keepdims=True)
    lo = np.take_along_axis(ordered, np.maximum(count - 1, 0) // 2, axis=1)
    hi = np.take_along_axis(ordered, count // 2, axis=1)
    out = 0.5 * (lo + hi)[:, 0]
    out[count[:, 0] == 0] = np.nan
    return out


class RestDetector:
    """
    Decide from a pose stream when the object is at rest, and where.

    ``window`` [s] of samples (at least ``min_samples`` inliers) is tested for a
    significant slope with confidence ``k`` standard errors; rest is declared after
    ``settle`` [s] of still run; ``rest_speed`` [m/s] is a physical floor under the
    slope threshold (``rest_speed / radius`` [m] for the yaw); ``position_floor`` [m]
    and ``angle_floor`` [rad] keep a noise-free stream well posed; ``resolution`` [m]
    (``resolution / radius`` for the yaw) is added to every gate, so motion below
    it never ends a run; ``min_bump`` [m] (``min_bump / radius`` for the yaw) is the
    smallest mean shift counted as a bump; ``history`` samples of track are kept.
    """

    def __init__(self, window=0.2, min_samples=6, k=5.0, settle=0.05, rest_speed=1e-3,
                 radius=0.05, position_floor=1e-7, angle_floor=1e-7, history=4096,
                 resolution=1e-5, min_bump=5e-4):
        self.window, self.min_samples, self.k, self.settle = window, min_samples, k, settle
        self.rest_speed, self.radius = rest_speed, radius
        self.resolution, self.min_bump = resolution, min_bump
        self.floors = np.array([position_floor, position_floor, angle_floor])
        self._recent = deque(maxlen=max(4 * min_samples, 64))
        self.track = deque(maxlen=history)    #: (t, x, y, θ) since the last reset
        self.position_noise = None            #: [m] tracker noise per axis, learnt from still runs
        self.angle_noise = None               #: [rad]
        self._noise_dof = 0.0                 #: samples the noise rests on
        self._prior = None                    #: (position var, angle var, dof) of past runs
        self._outlier_counts = list(OUTLIER_PRIOR)   #: (outliers, samples) of still runs
        self.restarts = 0                     #: still runs left again since the last reset
        self.restart_times = []               #: [s] when each restart was found
        self.motion_time = None               #: [s] first sample of the motion after reset
        self.reset(-math.inf)

    # -- control -------------------------------------------------------------
    def reset(self, t, reference: Pose2D = None):
        """
        Forget everything before ``t`` [s]; with a ``reference``, rest needs motion away from it.

        Called when a strike is sent, with the pose it was planned from.  What was
        learnt (the tracker's noise and outlier rate) is kept.
        """
        self._fold_run()
        self._since = t
        self._recent.clear()
        self.track.clear()
        self._reference = reference
        self._require_motion = reference is not None
        self.motion_time = None
        self._moving = []
        self._pass_since = None
        self._run = None
        self._declared = False
        self._off = []
        self.restarts = 0
        self.restart_times = []
        self._learnt_noise()

    @property
    def motion_seen(self):
        """Whether motion away from the reference pose has been seen since the reset."""
        return self.motion_time is not None or not self._require_motion

    @property
    def at_rest(self):
        """Whether the object is at rest now (after the motion, when one is required)."""
        return self._run is not None and self._declared and len(self._off) < 2

    @property
    def suspended(self):
        """Whether a still run is interrupted by two or more outliers in a row (not at rest)."""
        return self._run is not None and len(self._off) >= 2

    @property
    def outlier_rate(self):
        """Fraction of still-run samples rejected as outliers (with a 5 % prior)."""
        outliers, samples = self._outlier_counts
        return outliers / samples

    # -- samples ---------------------------------------------------------------
    def add(self, t, pose: Pose2D):
        """Take one tracker sample at time ``t`` [s]; samples from before the reset are ignored."""
        if t < self._since:
            return
        theta = pose.theta
        if self.track:   # keep yaw continuous across ±π
            theta += 2.0 * math.pi * round((self.track[-1][3] - theta) / (2.0 * math.pi))
        sample = (t, pose.x, pose.y, theta)
        self.track.append(sample)
        if not self.motion_seen:
            self._watch_motion(sample)
            return
        self._recent.append(sample)
        if self._run is not None:
            self._extend(sample)
        run = self._run
        if run is None or self.suspended or (not self._declared and not self._off):
            self._test_window(t)

    def _watch_motion(self, sample):
        """Motion: so many samples in a row off the reference that outliers would rarely give."""
        if not self._moved(sample):
            self._moving = []
            self._recent.append(sample)
            return
        self._moving.append(sample)
        if len(self._moving) >= self._run_length(FALSE_MOTION):
            self.motion_time = self._moving[0][0]
            self._recent.clear()
            self._recent.extend(self._moving)
            self._moving = []

    def _run_length(self, chance):
        """Return the fewest outliers in a row rarer than ``chance`` at the learnt rate."""
        rate = min(max(self.outlier_rate, 1e-3), 0.5)
        return max(2, math.ceil(math.log(chance) / math.log(rate) - 1e-9))

    def _count(self, outliers, samples):
        counts = self._outlier_counts
        counts[0] += outliers
        counts[1] += samples
        if counts[1] > 5000.0:   # forget slowly: the rate may change
            counts[0], counts[1] = 0.5 * counts[0], 0.5 * counts[1]

    def _combined(self):
        """(position variance, angle variance, dof) of the noise: past runs and the current."""
        run = self._run
        pv, av, dof = self._prior if self._prior is not None else (0.0, 0.0, 0.0)
        if self._prior is None and run is not None and run.n < 8:
            return self._provisional
        if run is not None and run.n >= 2:
            var, nu = run.variance(), run.n - 1.0
            pv = (dof * pv + nu * 0.5 * (var[0] + var[1])) / (dof + nu)
            av = (dof * av + nu * var[2]) / (dof + nu)
            dof += nu
        return pv, av, dof

    def _learnt_noise(self):
        pv, av, dof = self._combined()
        if dof > 0.0:
            self.position_noise, self.angle_noise = math.sqrt(pv), math.sqrt(av)
            self._noise_dof = dof

    def _fold_run(self):
        """Keep the noise learnt from the current run (weighing past runs ≤ PRIOR_DOF)."""
        if self._prior is None and (getattr(self, '_run', None) is None or self._run.n < 2):
            return
        if self._run is not None:
            self._run = self._run.cleaned(self.floors, self._tolerance())
        pv, av, dof = self._combined()
        self._prior = (pv, av, min(dof, PRIOR_DOF))

    def _noise(self):
        pos = self.position_noise if self.position_noise is not None else self.floors[0]
        ang = self.angle_noise if self.angle_noise is not None else self.floors[2]
        return max(pos, self.floors[0]), max(ang, self.floors[2])

    def _scale(self, gate=False):
        """Per-axis noise σ; for a ``gate``, widened while it rests on few samples (1 + 4/dof)."""
        pos, ang = self._noise()
        wide = 1.0 + 4.0 / max(self._noise_dof, 1.0) if gate else 1.0
        return np.array([pos, pos, ang]) * wide

    def _tolerance(self):
        return np.array([self.resolution, self.resolution, self.resolution / self.radius])

    def _moved(self, sample):
        ref = self._reference
        pos_noise, ang_noise = self._noise()
        d = math.hypot(sample[1] - ref.x, sample[2] - ref.y)
        turn = abs(wrap(sample[3] - ref.theta))
        return (d > MOTION_SIGMAS * pos_noise + 1e-4) or (turn > MOTION_SIGMAS * ang_noise + 1e-4)

    # -- the window test -------------------------------------------------------
    def _test_window(self, t):
        result = self._still_window(t)
        if result is None:   # the newest sample is an outlier: no news
            return
        still, scatter = result
        run = self._run
        if still is None:
            if run is not None and not self._declared and not self.suspended:
                # A premature stop (a slide's last millimetres pass the test now and then):
                # not yet a stop that counts, so no restart.
                self._run, self._off, self._pass_since = None, [], None
                self._learnt_noise()
            return
        if run is None:
            self._start_run(still, scatter, t)
        elif self.suspended:   # still again: elsewhere (a bump), or back where it was
            gate = GATE_SIGMAS * self._scale(gate=True) + self._tolerance()
            if np.any(np.abs(still[:, 1:].mean(axis=0) - run.mean()) > gate):
                self._leave(t)
                self._start_run(still, scatter, t)

    def _still_window(self, t):
        """
        Test the newest window: (inlier rows, scatter) when still, (None, None) when moving.

        None when the newest sample is an outlier of the window.  The window is
        ``window`` [s] back, or farther until it holds ``min_samples`` inliers.
        """
        recent = np.array(self._recent)
        need = self.min_samples
        m = max(int(np.sum(recent[:, 0] >= t - self.window)), need)
        while True:
            rows = recent[-m:]
            if len(rows) < need or rows[-1, 0] - rows[0, 0] <= 0.0:
                return None, None
            inlier = self._inliers(rows)
            deficit = need - int(inlier.sum())
            if deficit <= 0 or m >= len(recent):
                break
            m = min(len(recent), m + deficit)
        if not inlier[-1]:
            return None
        if inlier.sum() < max(need - 1, 3):
            return None, None
        good = rows[inlier]
        tc = good[:, 0] - good[:, 0].mean()
        stt = float(tc @ tc)
        if stt <= 0.0:
            return None, None
        qc = good[:, 1:] - good[:, 1:].mean(axis=0)
        slope = tc @ qc / stt
        resid = qc - np.outer(tc, slope)
        scatter = np.maximum(np.sqrt(np.sum(resid * resid, axis=0) / max(len(good) - 2, 1)),
                             self.floors)
        se = np.maximum(scatter, self._scale()) / math.sqrt(stt)
        v_floor = np.array([self.rest_speed, self.rest_speed, self.rest_speed / self.radius])
        if np.any(np.abs(slope) > self.k * se + v_floor):
            return None, None
        return good, scatter

    def _inliers(self, rows):
        """
        Rows within GATE_SIGMAS σ of a robust line: σ the learnt noise, else the residuals' MAD.

        Once the noise is known the window's own scale is not used: a window of seven
        samples holds four outliers now and then, and its MAD is then theirs.
        """
        t = rows[:, 0] - rows[:, 0].mean()
        q = rows[:, 1:] - rows[-1, 1:]
        intercept, slope = _robust_line(t, q)
        resid = q - intercept - np.outer(t, slope)
        if self.position_noise is not None:
            scale = self._scale(gate=True)
        else:
            mad = np.median(np.abs(resid - np.median(resid, axis=0)), axis=0)
            scale = np.maximum(MAD_TO_SIGMA * mad, self.floors)
        return np.all(np.abs(resid) <= GATE_SIGMAS * scale + self._tolerance(), axis=1)

    # -- the still run ---------------------------------------------------------
    def _start_run(self, still, scatter, t):
        # From the newest sample on: the window's older samples may hold the slide's last mm.
        self._run = _Run(still[-1:])
        self._pass_since = t
        self._declared = False
        self._off = []
        # The first run ever: the window's scatter, until the run has its own.
        self._provisional = (0.5 * (scatter[0] ** 2 + scatter[1] ** 2), scatter[2] ** 2, 1.0)
        self._count(0, 1)
        self._learnt_noise()
        self._check_declared(t)

    def _check_declared(self, t):
        if not self._declared and t - self._pass_since >= self.settle and len(self._off) < 2:
            self._declared = True

    def _extend(self, sample):
        """Grow the run with an inlier, or count an outlier; find a bump; leave when it moved."""
        run, t = self._run, sample[0]
        scale = self._scale()
        gate = GATE_SIGMAS * self._scale(gate=True) * math.sqrt(1.0 + 1.0 / run.n) \
            + self._tolerance()
        if np.any(np.abs(np.array(sample[1:]) - run.mean()) > gate):
            self._off.append(sample)
            if len(self._off) >= self._run_length(FALSE_LEAVE):
                self._leave(t)
            return
        if self._off:   # back where it was: those were outliers
            run.outliers += len(self._off)
            self._count(len(self._off), len(self._off))
            self._off = []
        run.add(sample)
        self._count(0, 1)
        if run.n > 2 * STILL_RUN:   # enough for the mean; bound the memory
            kept = run.newest(STILL_RUN)
            kept.outliers = run.outliers
            self._run = run = kept
        elif run.n >= 16 and run.n & (run.n - 1) == 0:   # at 16, 32, 64, ... samples
            self._run = run = run.cleaned(self.floors, self._tolerance())
        self._learnt_noise()
        chi2, m = run.shift(scale, self.min_bump * self._tolerance() / self.resolution)
        if chi2 > SHIFT_CHI2:   # the newest m samples lie elsewhere: bumped
            self._leave(t, run.newest(m))
        self._check_declared(t)

    def _leave(self, t, new_run=None):
        """Count a restart (the stream left the run); continue with ``new_run`` or none."""
        self.restarts += 1
        self.restart_times.append(t)
        self._run, self._off, self._declared = new_run, [], False
        self._pass_since = None if new_run is None else new_run.first
        if new_run is not None:
            self._check_declared(t)
        self._learnt_noise()

    # -- results ---------------------------------------------------------------
    def estimate(self) -> RestEstimate:
        """Return the rest pose and its uncertainty, or None while not at rest."""
        if not self.at_rest:
            return None
        run = self._run
        n = run.n
        mean = run.mean()
        pos_noise, ang_noise = self._noise()
        return RestEstimate(Pose2D(float(mean[0]), float(mean[1]), float(mean[2])),
                            pos_noise / math.sqrt(n), ang_noise / math.sqrt(n),
                            pos_noise, ang_noise, n, run.first, run.last, run.outliers,
                            self.restarts)
