"""
The body interface: what every layer asks of an object, whatever its kind.

The planner, the sim, the estimator, the markers and the tools use it alone.  Every kind of
object (:class:`~.symmetric.sliding.SlidingObject`, rotationally symmetric, which slides
straight; :class:`~.planar.object.PlanarObject`, barbells and polygons, which curve) is a
:class:`Body`.  A *twist* ``(vx, vy, ω)`` is the velocity of the centre of mass
[m/s] and the spin [rad/s] just after a strike, in the body frame of the pose the object was
struck at; a *slide* is expressed in that same frame.  World frame REP-103/105 (x forward,
y left, yaw counter-clockwise), SI units.
"""

from __future__ import annotations

import abc
import bisect
from dataclasses import dataclass, field
import math
from typing import NamedTuple

import numpy as np

from .geometry import Pose2D
from .striker import ImpactResult

__all__ = ['Body', 'Circle', 'Motion', 'Polygon', 'Slide', 'StrikeOutcome', 'Trajectory',
           'kinetic_energy', 'require_body']


def kinetic_energy(mass, inertia, vx, vy, omega):
    """Kinetic energy ½ M |v|² + ½ I ω² [J] of a planar rigid body (SI)."""
    return 0.5 * mass * (vx * vx + vy * vy) + 0.5 * inertia * omega * omega


class Circle(NamedTuple):
    """A contact primitive: a disc of radius ``r`` [m] centred at (x, y) [m], body frame."""

    x: float
    y: float
    r: float


class Polygon(NamedTuple):
    """A contact primitive: a simple polygon, ``vertices`` (k × 2) [m] counter-clockwise."""

    vertices: np.ndarray


@dataclass(frozen=True)
class Slide:
    """Rest of one slide, in the body frame of the start pose."""

    x: float            #: rest position of the centre of mass [m]
    y: float            #: [m]
    theta: float        #: rest yaw relative to the start [rad], CCW positive
    duration: float     #: time to rest [s]


@dataclass(frozen=True)
class Trajectory:
    """
    States of one slide from strike to rest, in the frame the slide was asked in.

    Arrays of equal length; the last sample is the rest state.  For
    :meth:`SlidingObject.trajectory` (v0, ω0) that frame's x axis is the initial velocity
    (``y`` is then zero); for :meth:`Body.trajectory_twist` it is the body frame of the
    start pose.
    """

    t: np.ndarray  #: time since the strike [s]
    x: np.ndarray  #: position of the centre of mass [m]
    theta: np.ndarray  #: rotation since the strike [rad], CCW positive
    v: np.ndarray  #: speed of the centre of mass [m/s]
    omega: np.ndarray  #: angular velocity [rad/s]
    y: np.ndarray = field(default=None)  #: [m]; zeros for a straight slide along x
    vx: np.ndarray = field(default=None)  #: velocity of the centre of mass [m/s]; default v
    vy: np.ndarray = field(default=None)  #: [m/s]; default zeros (a slide along x)

    def __post_init__(self):
        zeros = np.zeros_like(np.asarray(self.x, dtype=float))
        for name, default in (('y', zeros), ('vx', self.v), ('vy', zeros)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, default)

    @classmethod
    def at_rest(cls):
        """Return the trajectory of an object that does not move."""
        z = np.zeros(1)
        return cls(z, z, z, z, z)


class Motion:
    """
    A slide as a function of time: the dense output of its exact samples.

    Built from a :class:`Trajectory` whose samples are exact states of the slide (start body
    frame); between two samples the position and the yaw are the cubic Hermite interpolants
    of the sampled positions and velocities (x' = vx, y' = vy, θ' = ω), the velocities linear.
    That is the dense output of an ODE solver of order 3: with the samples the slides take
    (a few hundred, denser where the state changes fastest) it is within ~1e-9 m of a
    symmetric object's exact slide and ~1e-7 m of a non-symmetric one's (the interpolant of
    its integrator's steps).  ``duration`` [s]; times before 0 are 0, after it the rest.

    Friction only takes energy, so ½M(|v|² + ρ²ω²) (ρ² = I/M) never grows: the sample at the
    start of an interval bounds the speed and the spin over all of it, and :meth:`travel`
    bounds how far a point of the body can move between two times.
    """

    def __init__(self, path: Trajectory, rho):
        self.rho = float(rho)
        self.t = [float(v) for v in path.t]
        self.rows = [tuple(map(float, r)) for r in
                     zip(path.x, path.y, path.theta, path.vx, path.vy, path.omega)]
        self.duration = self.t[-1]
        reach = np.sqrt(np.asarray(path.vx) ** 2 + np.asarray(path.vy) ** 2
                        + (self.rho * np.asarray(path.omega)) ** 2)
        self.reach = [float(v) for v in reach]
        steps = np.diff(np.asarray(self.t)) * reach[:-1]
        self.cum = [0.0] + [float(v) for v in np.cumsum(steps)]

    def _interval(self, t):
        return min(max(bisect.bisect_right(self.t, t) - 1, 0), len(self.t) - 2)

    def state(self, t):
        """Return (x, y, θ, vx, vy, ω) at time ``t`` [s] (start body frame)."""
        if t >= self.duration or len(self.t) < 2:
            return self.rows[-1][:3] + (0.0, 0.0, 0.0)
        t = max(t, 0.0)
        i = self._interval(t)
        h = self.t[i + 1] - self.t[i]
        a, b = self.rows[i], self.rows[i + 1]
        if h <= 0.0:
            return b
        u = (t - self.t[i]) / h
        h00, h10 = (1 + 2 * u) * (1 - u) ** 2, u * (1 - u) ** 2 * h
        h01, h11 = u * u * (3 - 2 * u), u * u * (u - 1) * h
        return (h00 * a[0] + h10 * a[3] + h01 * b[0] + h11 * b[3],
                h00 * a[1] + h10 * a[4] + h01 * b[1] + h11 * b[4],
                h00 * a[2] + h10 * a[5] + h01 * b[2] + h11 * b[5],
                a[3] + u * (b[3] - a[3]), a[4] + u * (b[4] - a[4]), a[5] + u * (b[5] - a[5]))

    def speed_bound(self, t):
        """Return bounds (|v| [m/s], |ω| [rad/s]) valid from ``t`` on, from the energy."""
        if t >= self.duration:
            return 0.0, 0.0
        r = self.reach[self._interval(max(t, 0.0))]
        return r, r / self.rho

    def travel(self, t):
        """
        Return a bound [m] on the path of the centre of mass from 0 to ``t``, and of ρ × turn.

        Non-decreasing in ``t``; ``travel(b) − travel(a)`` bounds both |Δ(centre)| and ρ|Δθ|
        over [a, b] (each is at most the energy bound times the time).
        """
        if t <= 0.0:
            return 0.0
        if t >= self.duration:
            return self.cum[-1]
        i = self._interval(t)
        return self.cum[i] + self.reach[i] * (t - self.t[i])


@dataclass(frozen=True)
class StrikeOutcome:
    """A strike played on a body at rest: the impact, the twist it leaves and the rest pose."""

    hit: ImpactResult   #: velocities just after the impact (world frame)
    twist: tuple        #: (vx [m/s], vy [m/s], ω [rad/s]) in the body frame of the start pose
    rest: Pose2D        #: world pose at rest
    duration: float     #: time from the strike to rest [s]


class Body(abc.ABC):
    """
    A rigid object sliding on a table with Coulomb friction: the one interface of every kind.

    Attributes (SI): ``mass`` [kg], ``inertia`` [kg m²] about the centre of mass,
    ``radius`` [m] (largest distance of the boundary from the centre of mass), ``friction``
    μ of the table, ``gravity`` [m/s²].  Subclasses implement the abstract methods; the rest
    is written once here, in their terms.
    """

    mass: float
    inertia: float
    radius: float
    friction: float
    gravity: float

    @abc.abstractmethod
    def with_friction(self, friction) -> Body:
        """Return the same object on a surface of another μ (sharing what does not depend on μ)."""

    def warm_up(self) -> Body:
        """Build now what the first slide would otherwise build; returns self."""
        return self

    def fresh_copy(self) -> Body:
        """
        Return a copy sharing all this object has built and none of what it remembers.

        A kind that remembers earlier calls (a planar object's inverse roots, which choose
        where Newton starts) answers through the copy as a new object would, bit for bit:
        an atlas's goal does not depend on the goals solved before it.  A kind that
        remembers nothing returns itself.
        """
        return self

    # -- the slide -----------------------------------------------------------------------------
    @abc.abstractmethod
    def slide_twist(self, vx, vy, omega):
        """Return the rest of the slide after a twist: a :class:`Slide` (or a richer result)."""

    @abc.abstractmethod
    def inverse_twist(self, x, y, theta):
        """Return the least-energy twist (vx, vy, ω) whose slide rests at (x, y, θ)."""

    @abc.abstractmethod
    def trajectory_twist(self, vx, vy, omega, n=200) -> Trajectory:
        """Return the sampled slide after a twist (start body frame); the last sample at rest."""

    def motion(self, vx, vy, omega) -> Motion:
        """Return the slide after a twist as a function of time (:class:`Motion`)."""
        return Motion(self.trajectory_twist(vx, vy, omega, n=200),
                      math.sqrt(self.inertia / self.mass))

    def energy(self, vx, vy, omega):
        """Return the kinetic energy [J] of a twist."""
        return kinetic_energy(self.mass, self.inertia, vx, vy, omega)

    # -- the strike ----------------------------------------------------------------------------
    @abc.abstractmethod
    def strike(self, striker, pose: Pose2D, contact, normal_yaw, velocity) -> StrikeOutcome:
        """
        Strike the body at rest at ``pose`` and let it slide (world frame).

        ``contact`` (x, y) [m] on the boundary, ``normal_yaw`` [rad] the inward normal there,
        ``velocity`` (vx, vy) [m/s] the striker's.  Raises ValueError when the contact is off
        the boundary or the striker does not approach.
        """

    @abc.abstractmethod
    def strike_for_twist(self, striker, pose: Pose2D, twist, check_speed=True):
        """
        Return the strike (world frame) that gives the body at rest at ``pose`` a twist.

        ``twist`` (vx [m/s], vy [m/s], ω [rad/s]) in the body frame; a
        :class:`~.striker.Strike`, the inverse of :meth:`strike`.  Raises
        :class:`~.striker.InfeasibleStrike` when the twist lies outside the friction cone,
        or (``check_speed``) needs more than ``striker.max_speed``.
        """

    def cone_limit(self, striker):
        """
        Return the largest |ω| R / v a strike can give, the same for every contact (eq. 38).

        None when there is no such single friction cone: for a non-symmetric object the
        reachable twists depend on where it is struck.
        """
        return None

    # -- the boundary --------------------------------------------------------------------------
    @abc.abstractmethod
    def outline(self, n=32):
        """Return a closed list of body-frame boundary points [m] (first repeated last)."""

    @abc.abstractmethod
    def boundary_point(self, pose, contact, tolerance):
        """
        Return the nearest boundary point to a world contact point and its inward normal.

        Returns ((x, y) [m], normal yaw [rad]) in the world frame; None when the contact is
        more than ``tolerance`` [m] off the boundary.
        """

    def inward_normal(self, pose, contact, tolerance):
        """Return the yaw [rad] of the inward normal at a world contact point (None off it)."""
        found = self.boundary_point(pose, contact, tolerance)
        return None if found is None else found[1]

    def contact_shapes(self):
        """
        Return the body's contact geometry: a tuple of :class:`Circle` / :class:`Polygon`.

        What an impact with another body or a cushion meets (body frame).  The default is
        the outline as a polygon; a kind whose boundary is made of discs or a polygon says so.
        """
        ring = np.asarray(self.outline(64), dtype=float)[:-1]
        return (Polygon(ring),)

    def distance(self, pose: Pose2D, point):
        """
        Return the signed distance [m] from a world point to the boundary (> 0 outside).

        Measured to the outline (:meth:`outline`), which is exact for polygons and discs and
        a fine polyline for rounded ends.
        """
        local = np.asarray(pose.inverse().apply(point))
        ring = np.asarray(self.outline(64), dtype=float)
        a, b = ring[:-1], ring[1:]
        ab = b - a
        t = np.clip(np.einsum('ij,ij->i', local - a, ab) / np.einsum('ij,ij->i', ab, ab), 0, 1)
        gap = float(np.min(np.hypot(*(a + t[:, None] * ab - local).T)))
        # Even-odd rule: a ray along +x crosses the outline an odd number of times from inside.
        up = (a[:, 1] > local[1]) != (b[:, 1] > local[1])
        with np.errstate(divide='ignore', invalid='ignore'):
            cross = a[:, 0] + (local[1] - a[:, 1]) * ab[:, 0] / ab[:, 1]
        inside = int(np.count_nonzero(up & (cross > local[0]))) % 2 == 1
        return -gap if inside else gap

    def support_point(self, pose: Pose2D, yaw):
        """Return the world boundary point [m] farthest along the world direction ``yaw``."""
        ring = np.asarray(self.outline(64), dtype=float)
        c, s = math.cos(yaw - pose.theta), math.sin(yaw - pose.theta)
        k = int(np.argmax(ring[:, 0] * c + ring[:, 1] * s))
        return pose.apply(ring[k])

    # -- world paths, written once -------------------------------------------------------------
    def rest_pose(self, pose: Pose2D, twist) -> Pose2D:
        """Return the world rest pose after a twist given at ``pose``."""
        r = self.slide_twist(*twist)
        return pose.compose(Pose2D(r.x, r.y, r.theta))

    def world_path(self, pose: Pose2D, twist, n=60):
        """Return world (t [s], x [m], y [m], θ [rad]) arrays of the slide after a twist."""
        path = self.trajectory_twist(*twist, n=n)
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        x = pose.x + c * path.x - s * path.y
        y = pose.y + s * path.x + c * path.y
        return path.t, x, y, pose.theta + path.theta


def require_body(obj):
    """Return ``obj`` if it is a :class:`Body`; raise TypeError naming what it is otherwise."""
    if not isinstance(obj, Body):
        raise TypeError(f'obj must be a Body (SlidingObject or PlanarObject); got '
                        f'{type(obj).__name__}')
    return obj
