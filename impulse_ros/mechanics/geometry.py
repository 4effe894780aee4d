"""
Planar geometry shared by every layer: poses, angles and the pose after a slide.

Poses are (x [m], y [m], θ [rad]) in a fixed world frame (REP-105 ``odom``,
REP-103 axes: x forward, y left, yaw counter-clockwise).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

__all__ = ['Pose2D', 'wrap_angle', 'rotate', 'pose_after_slide', 'slide_path']

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Angle in (−π, π] [rad]."""
    wrapped = math.remainder(float(angle), TWO_PI)
    return math.pi if wrapped == -math.pi else wrapped


def rotate(vec, angle):
    """Planar vector ``vec`` rotated counter-clockwise by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return (c * vec[0] - s * vec[1], s * vec[0] + c * vec[1])


@dataclass(frozen=True)
class Pose2D:
    """Planar pose: position [m] and yaw [rad] in the world frame."""

    x: float
    y: float
    theta: float = 0.0

    def __post_init__(self):
        for name in ('x', 'y', 'theta'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'pose {name} must be finite; got {getattr(self, name)!r}')

    def distance_to(self, other):
        """Euclidean distance between the positions [m]."""
        return math.hypot(other.x - self.x, other.y - self.y)

    def angle_error(self, other):
        """|θ_other − θ| wrapped to [0, π] [rad]."""
        return abs(wrap_angle(other.theta - self.theta))

    def toward(self, other, fraction, rotation=None):
        """
        Interpolate ``fraction`` of the way to ``other``, turning by ``fraction · rotation``.

        ``rotation`` [rad] defaults to the shortest turn, ``wrap(θ_other − θ)``;
        a plan that turns the long way round passes its own branch.
        """
        turn = wrap_angle(other.theta - self.theta) if rotation is None else rotation
        return Pose2D(
            self.x + fraction * (other.x - self.x),
            self.y + fraction * (other.y - self.y),
            self.theta + fraction * turn,
        )

    def heading_to(self, other):
        """Direction from this position to ``other``'s [rad]."""
        return math.atan2(other.y - self.y, other.x - self.x)


def slide_path(start: Pose2D, heading, distance, rotation):
    """
    World (x, y, θ) after sliding ``distance`` [m] along ``heading``, turning by ``rotation``.

    A rotationally symmetric object slides straight along its initial velocity
    (paper §3.1), so this is the whole of its world path.  ``distance`` and
    ``rotation`` may be arrays of equal shape (a trajectory); so are the results.
    """
    distance = np.asarray(distance, dtype=float)
    return (
        start.x + distance * math.cos(heading),
        start.y + distance * math.sin(heading),
        start.theta + np.asarray(rotation, dtype=float),
    )


def pose_after_slide(start: Pose2D, heading, distance, rotation) -> Pose2D:
    """Rest pose after sliding ``distance`` [m] straight along ``heading``, turned ``rotation``."""
    x, y, theta = slide_path(start, heading, distance, rotation)
    return Pose2D(float(x), float(y), float(theta))
