"""
Rest detection and rest-pose estimation on a noisy, gappy pose stream.

A camera tracker reports the pose with noise (σ up to ~1 mm, 0.01 rad), drops
samples, adds latency and now and then reports a wrong pose (an outlier).  The
detector needs no noise parameter: each window of recent samples is tested on
its own scatter.  Per axis (x, y, θ) it fits a straight line in time after
discarding outliers by median/MAD; the puck is still when no slope is
significant, ``|b| ≤ k·SE(b) + v_floor``, and the test has held for
``settle`` seconds.  A slide decelerating at μg through the window shows a
slope many standard errors large (≥ ~13 SE for a window wholly before the
stop), so a sliding puck is not declared at rest; the ``settle`` time covers
the last millimetre of a slide that ends inside the window.

After a strike, rest is declared only once motion *caused by that strike* has
been seen: two consecutive samples farther than the noise from the pre-strike
rest pose.  Samples queued before the strike show the old pose and can never
satisfy that, and one outlier is not two samples.

The rest pose is the mean of the still samples, which keeps growing while the
puck stays still; its standard error is the scatter over √n.  Times are in
seconds of physical time (the caller converts a faster-than-real-time clock).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from ..mechanics import Pose2D

__all__ = ['RestDetector', 'RestEstimate']

MAD_TO_SIGMA = 1.4826      #: σ of a normal distribution per median absolute deviation
OUTLIER_MADS = 8.0         #: samples farther than this many σ from the window median are outliers
MOTION_SIGMAS = 6.0        #: displacement (in noise σ) that counts as motion
STILL_RUN = 2000           #: still samples kept for the rest-pose mean


@dataclass(frozen=True)
class RestEstimate:
    """The estimated rest pose and what it rests on."""

    pose: Pose2D              #: mean of the still samples (world frame)
    position_sigma: float     #: [m] standard error of the mean position, per axis
    angle_sigma: float        #: [rad] standard error of the mean yaw
    position_noise: float     #: [m] scatter of one sample (the tracker's noise floor)
    angle_noise: float        #: [rad]
    samples: int              #: still samples averaged
    since: float              #: [s] time of the first still sample
    last: float               #: [s] time of the newest still sample


class RestDetector:
    """
    Decide from a pose stream when the object is at rest, and where.

    ``window`` [s] of samples (at least ``min_samples``) is tested for a
    significant slope with confidence ``k`` standard errors; ``rest_speed``
    [m/s] is a physical floor under the slope threshold (``rest_speed /
    radius`` for the yaw); ``position_floor`` [m] and ``angle_floor`` [rad]
    keep a noise-free stream well posed.
    """

    def __init__(self, window=0.2, min_samples=6, k=5.0, settle=0.05, rest_speed=1e-3,
                 radius=0.05, position_floor=1e-7, angle_floor=1e-7, history=4096):
        self.window, self.min_samples, self.k, self.settle = window, min_samples, k, settle
        self.rest_speed, self.radius = rest_speed, radius
        self.floors = np.array([position_floor, position_floor, angle_floor])
        self._recent = deque(maxlen=max(4 * min_samples, 64))
        self.track = deque(maxlen=history)    #: (t, x, y, θ) since the last reset
        self.position_noise = None            #: [m] tracker noise, learnt from still windows
        self.angle_noise = None               #: [rad]
        self._reference = None
        self._require_motion = False
        self._outside = 0
        self.motion_time = None               #: [s] first sample of the motion after reset
        self._pass_since = None
        self._still = []                      #: samples of the current still run
        self.reset(-math.inf)

    # -- control -------------------------------------------------------------
    def reset(self, t, reference: Pose2D = None):
        """
        Forget everything before ``t`` [s]; with a ``reference``, rest needs motion away from it.

        Called when a strike is sent, with the pose it was planned from.
        """
        self._since = t
        self._recent.clear()
        self.track.clear()
        self._reference = reference
        self._require_motion = reference is not None
        self.motion_time = None
        self._outside = 0
        self._pass_since = None
        self._still = []

    @property
    def motion_seen(self):
        """Whether motion away from the reference pose has been seen since the reset."""
        return self.motion_time is not None or not self._require_motion

    @property
    def at_rest(self):
        """Whether the object is at rest now (after the motion, when one is required)."""
        return bool(self._still)

    # -- samples ---------------------------------------------------------------
    def add(self, t, pose: Pose2D):
        """Take one tracker sample at time ``t`` [s]; samples from before the reset are ignored."""
        if t < self._since:
            return
        theta = pose.theta
        if self._recent:   # keep yaw continuous across ±π
            theta += 2.0 * math.pi * round((self._recent[-1][3] - theta) / (2.0 * math.pi))
        sample = (t, pose.x, pose.y, theta)
        self.track.append(sample)
        if not self.motion_seen:
            if self._moved(sample):
                self._outside += 1
                if self._outside >= 2:
                    self.motion_time = self._recent[-1][0] if self._recent else t
                    self._recent.clear()
                    self._outside = 0
            else:
                self._outside = 0
            self._recent.append(sample)
            return
        self._recent.append(sample)
        if self._still:
            self._extend_still(sample)
        else:
            self._test_window(t)

    def _noise(self):
        pos = self.position_noise if self.position_noise is not None else self.floors[0]
        ang = self.angle_noise if self.angle_noise is not None else self.floors[2]
        return max(pos, self.floors[0]), max(ang, self.floors[2])

    def _moved(self, sample):
        ref = self._reference
        pos_noise, ang_noise = self._noise()
        d = math.hypot(sample[1] - ref.x, sample[2] - ref.y)
        turn = abs(math.remainder(sample[3] - ref.theta, 2.0 * math.pi))
        return (d > MOTION_SIGMAS * pos_noise + 1e-4) or (turn > MOTION_SIGMAS * ang_noise + 1e-4)

    def _window(self, t):
        rows = [s for s in self._recent if s[0] >= t - self.window]
        if len(rows) < self.min_samples:
            rows = list(self._recent)[-self.min_samples:]
        return np.array(rows)

    def _test_window(self, t):
        rows = self._window(t)
        still, scatter = self._still_window(rows)
        if still is None:
            self._pass_since = None
            return
        if self._pass_since is None:
            self._pass_since = t
        if t - self._pass_since >= self.settle:
            self._still = [tuple(r) for r in still]
            self._learn_noise(scatter)

    def _still_window(self, rows):
        """Inlier rows when the window shows no significant motion, else (None, None)."""
        n = len(rows)
        if n < self.min_samples or rows[-1, 0] - rows[0, 0] <= 0.0:
            return None, None
        q = rows[:, 1:]
        med = np.median(q, axis=0)
        scale = np.maximum(MAD_TO_SIGMA * np.median(np.abs(q - med), axis=0), self.floors)
        inlier = np.all(np.abs(q - med) <= OUTLIER_MADS * scale, axis=1)
        if not inlier[-1] or inlier.sum() < max(self.min_samples - 1, 0.8 * n):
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
        v_floor = np.array([self.rest_speed, self.rest_speed, self.rest_speed / self.radius])
        if np.any(np.abs(slope) > self.k * scatter / math.sqrt(stt) + v_floor):
            return None, None
        return good, scatter

    def _extend_still(self, sample):
        """Grow the still run, or end it when two samples in a row leave it (one is an outlier)."""
        run = np.array(self._still)
        mean = run[:, 1:].mean(axis=0)
        pos_noise, ang_noise = self._noise()
        gate = np.array([pos_noise, pos_noise, ang_noise]) * OUTLIER_MADS + self.floors
        if np.all(np.abs(np.array(sample[1:]) - mean) <= gate):
            self._outside = 0
            self._still.append(sample)
            if len(self._still) > 2 * STILL_RUN:   # enough for the mean; bound the memory
                self._still = self._still[-STILL_RUN:]
            return
        self._outside += 1
        if self._outside >= 2:   # it moves again (bumped, or the rest was premature)
            self._still, self._pass_since, self._outside = [], None, 0

    def _learn_noise(self, scatter):
        pos, ang = float(max(scatter[0], scatter[1])), float(scatter[2])
        if self.position_noise is None:
            self.position_noise, self.angle_noise = pos, ang
        else:   # slow average: one odd window does not move the floor much
            self.position_noise = 0.8 * self.position_noise + 0.2 * pos
            self.angle_noise = 0.8 * self.angle_noise + 0.2 * ang

    # -- results ---------------------------------------------------------------
    def estimate(self) -> RestEstimate:
        """Return the rest pose and its uncertainty, or None while not at rest."""
        if not self._still:
            return None
        run = np.array(self._still)
        n = len(run)
        mean = run[:, 1:].mean(axis=0)
        spread = run[:, 1:].std(axis=0, ddof=1) if n > 1 else np.zeros(3)
        pos_noise, ang_noise = self._noise()
        pos_noise = max(pos_noise, float(max(spread[0], spread[1])))
        ang_noise = max(ang_noise, float(spread[2]))
        return RestEstimate(Pose2D(float(mean[0]), float(mean[1]), float(mean[2])),
                            pos_noise / math.sqrt(n), ang_noise / math.sqrt(n),
                            pos_noise, ang_noise, n, float(run[0, 0]), float(run[-1, 0]))
