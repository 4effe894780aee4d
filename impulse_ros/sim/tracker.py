"""
A camera tracker's view of the true pose: noise, dropped samples, latency, outliers.

Each sample of the true pose is dropped with probability ``dropout``, or else
gets Gaussian noise (σ ``position`` [m] per axis, ``angle`` [rad]), is with
probability ``outliers`` replaced by a wrong pose ``outlier_distance`` [m] off
in a random direction, and is delivered ``latency`` [s] later.  All draws come
from one seeded generator, so a run is reproducible.
"""
from __future__ import annotations

from collections import deque
import math

import numpy as np

from ..mechanics import Pose2D
from ..mechanics import validate as check

__all__ = ['Tracker']


class Tracker:
    """Noisy, delayed observations of a pose; everything off by default (a perfect tracker)."""

    def __init__(self, position=0.0, angle=0.0, dropout=0.0, latency=0.0, outliers=0.0,
                 outlier_distance=0.05, seed=0):
        self.position = self.angle = self.dropout = self.latency = self.outliers = 0.0
        self.outlier_distance = 0.05
        self.configure(position, angle, dropout, latency, outliers, outlier_distance)
        self.rng = np.random.default_rng(seed)
        self._queue = deque()

    def configure(self, position, angle, dropout, latency, outliers, outlier_distance=None):
        """
        Take new noise settings, each checked (ValueError naming it); samples in flight stay.

        σ ``position`` [m] and ``angle`` [rad] ≥ 0, probabilities ``dropout`` and ``outliers``
        in [0, 1], ``latency`` [s] ≥ 0, ``outlier_distance`` [m] ≥ 0 (None keeps it).
        """
        values = (check.nonnegative('tracker position σ', position, 'm'),
                  check.nonnegative('tracker angle σ', angle, 'rad'),
                  check.real('tracker dropout', dropout, '', 0.0, 1.0),
                  check.nonnegative('tracker latency', latency, 's'),
                  check.real('tracker outliers', outliers, '', 0.0, 1.0),
                  self.outlier_distance if outlier_distance is None else
                  check.nonnegative('tracker outlier_distance', outlier_distance, 'm'))
        (self.position, self.angle, self.dropout, self.latency, self.outliers,
         self.outlier_distance) = values

    def observe(self, t, pose: Pose2D):
        """Sample the true ``pose`` at time ``t`` [s] (what the camera sees then)."""
        rng = self.rng
        if self.dropout > 0.0 and rng.random() < self.dropout:
            return
        x, y, theta = pose.x, pose.y, pose.theta
        if self.position > 0.0:
            x, y = x + rng.normal(0.0, self.position), y + rng.normal(0.0, self.position)
        if self.angle > 0.0:
            theta += rng.normal(0.0, self.angle)
        if self.outliers > 0.0 and rng.random() < self.outliers:
            direction = rng.uniform(0.0, 2.0 * math.pi)
            x += self.outlier_distance * math.cos(direction)
            y += self.outlier_distance * math.sin(direction)
        self._queue.append((t + self.latency, Pose2D(x, y, theta)))

    def due(self, t):
        """Return the samples whose delivery time has come by ``t`` [s], oldest first."""
        out = []
        while self._queue and self._queue[0][0] <= t:
            out.append(self._queue.popleft()[1])
        return out

    def clear(self):
        """Forget samples in flight (after a teleport)."""
        self._queue.clear()
