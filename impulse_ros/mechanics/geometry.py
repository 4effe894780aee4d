"""
Planar geometry shared by every layer: poses, angles and the pose after a slide.

Poses are (x [m], y [m], θ [rad]) in a fixed world frame (REP-105 ``odom``,
REP-103 axes: x forward, y left, yaw counter-clockwise).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from . import validate as check

__all__ = ['Pose2D', 'wrap_angle', 'wrap', 'rotate', 'pose_after_slide', 'segment_distance',
           'slide_path']

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Angle in (−π, π] [rad]."""
    return wrap(check.real('angle', angle, 'rad'))


def wrap(angle):
    """Angle in (−π, π] [rad] of a float, unchecked: :func:`wrap_angle` for hot loops."""
    wrapped = math.remainder(angle, TWO_PI)
    return math.pi if wrapped == -math.pi else wrapped


def rotate(vec, angle):
    """Planar vector ``vec`` rotated counter-clockwise by ``angle`` [rad]."""
    x, y = check.point('vec', vec, '')
    angle = check.real('angle', angle, 'rad')
    c, s = math.cos(angle), math.sin(angle)
    return (c * x - s * y, s * x + c * y)


@dataclass(frozen=True)
class Pose2D:
    """Planar pose: position [m] and yaw [rad] in the world frame."""

    x: float
    y: float
    theta: float = 0.0

    def __post_init__(self):
        if (type(self.x) is float and type(self.y) is float and type(self.theta) is float
                and math.isfinite(self.x + self.y + self.theta)):
            return                        # finite floats already: nothing to check or convert
        for name, unit in (('x', 'm'), ('y', 'm'), ('theta', 'rad')):
            object.__setattr__(
                self, name, check.real(f'pose {name}', getattr(self, name), unit)
            )

    def __iter__(self):
        """Unpack as (x, y, θ)."""
        return iter((self.x, self.y, self.theta))

    def distance_to(self, other):
        """Euclidean distance between the positions [m]."""
        check.instance('other', other, Pose2D)
        return math.hypot(other.x - self.x, other.y - self.y)

    def angle_error(self, other):
        """|θ_other − θ| wrapped to [0, π] [rad]."""
        check.instance('other', other, Pose2D)
        return abs(wrap_angle(other.theta - self.theta))

    def toward(self, other, fraction, rotation=None):
        """
        Interpolate ``fraction`` of the way to ``other``, turning by ``fraction · rotation``.

        ``rotation`` [rad] defaults to the shortest turn, ``wrap(θ_other − θ)``;
        a plan that turns the long way round passes its own branch.
        """
        check.instance('other', other, Pose2D)
        fraction = check.real('fraction', fraction)
        turn = (
            wrap_angle(other.theta - self.theta)
            if rotation is None
            else check.real('rotation', rotation, 'rad')
        )
        return Pose2D(
            self.x + fraction * (other.x - self.x),
            self.y + fraction * (other.y - self.y),
            self.theta + fraction * turn,
        )

    def heading_to(self, other):
        """Direction from this position to ``other``'s [rad]."""
        check.instance('other', other, Pose2D)
        return math.atan2(other.y - self.y, other.x - self.x)

    # SE(2): a pose is also the transform from its body frame to the world.
    def compose(self, local):
        """Return the pose ``local`` (given in this pose's body frame) in the world (SE(2))."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(self.x + c * local.x - s * local.y, self.y + s * local.x + c * local.y,
                      self.theta + local.theta)

    def inverse(self):
        """Return the inverse transform: the world origin seen from this pose's body frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, -self.theta)

    def relative(self, other):
        """Return ``other`` in this pose's body frame: ``self.compose(result) == other``."""
        return self.inverse().compose(other)

    def apply(self, point):
        """Map a body-frame point (x, y) [m] to the world."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return (self.x + c * point[0] - s * point[1], self.y + s * point[0] + c * point[1])


def slide_path(start: Pose2D, heading, distance, rotation):
    """
    World (x, y, θ) after sliding ``distance`` [m] along ``heading``, turning by ``rotation``.

    A rotationally symmetric object slides straight along its initial velocity
    (paper §3.1), so this is the whole of its world path.  ``distance`` and
    ``rotation`` may be arrays of equal shape (a trajectory); so are the results.
    """
    check.instance('start', start, Pose2D)
    heading = check.real('heading', heading, 'rad')
    distance = check.real_array('distance', distance, unit='m')
    rotation = check.real_array('rotation', rotation, unit='rad')
    if distance.shape != rotation.shape:
        raise ValueError(
            f'distance and rotation must have equal shapes; got {distance.shape}, {rotation.shape}'
        )
    return (
        start.x + distance * math.cos(heading),
        start.y + distance * math.sin(heading),
        start.theta + rotation,
    )


def pose_after_slide(start: Pose2D, heading, distance, rotation) -> Pose2D:
    """Rest pose after sliding ``distance`` [m] straight along ``heading``, turned ``rotation``."""
    x, y, theta = slide_path(start, heading, distance, rotation)
    return Pose2D(float(x), float(y), float(theta))


def segment_distance(p, a, b):
    """Return the distance [m] from point p to the segment a–b."""
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = 0.0 if ee == 0.0 else min(max(((p[0] - ax) * ex + (p[1] - ay) * ey) / ee, 0.0), 1.0)
    return math.hypot(p[0] - ax - t * ex, p[1] - ay - t * ey)
