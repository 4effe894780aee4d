"""
The simulated puck: its own impact model and the exact slide, on a clock the caller owns.

The impulse comes from :func:`mechanics.impact` (friction cone, slip,
restitution) with the sim's own object, striker and noise, never from the
planner's intent; the slide interpolates the exact coupled trajectory
(:meth:`SlidingObject.trajectory`).  Times are simulated seconds.

Everything the mechanics build lazily (a polygon's far-field wrench table, a
planar object's equivalent disc, a symmetric object's master trajectories) is
built by :func:`warm_up` when the puck gets its models, so a strike never pays
for it: the first strike of a barbell or polygon costs what any strike does.
"""
from __future__ import annotations

import math

import numpy as np

from ..mechanics import ErrorModel, impact, Pose2D, pose_after_slide, rotate
from ..mechanics.shapes import is_planar, planar_outcome

__all__ = ['SimulatedPuck', 'warm_up']

RIM_TOLERANCE = 0.05   #: contacts this far off the rim (relative to R) still hit it
WARM_UP_SPEED = 0.5    #: [m/s] of the rehearsal strike (at most the striker's limit)


def warm_up(obj, striker):
    """
    Build what a strike of ``obj`` needs now rather than on the first strike; returns ``obj``.

    A symmetric object builds its master trajectories (:meth:`SlidingObject.warm_up`).  A
    planar object builds, through :meth:`PlanarObject.with_friction` (which builds them once
    on ``obj`` and shares them with every copy, as the friction noise makes one per strike),
    its far-field wrench table and equivalent disc, then rehearses one off-centre strike (the
    impact and the whole slide) on that copy, so nothing is left to build in a strike.
    """
    if not is_planar(obj):
        return obj.warm_up()
    surface = obj.with_friction(obj.friction)
    at = Pose2D(0.0, 0.0, 0.0)
    found = obj.boundary_point(at, (-obj.radius, 0.3 * obj.radius), 2.0 * obj.radius)
    if found is None:   # cannot happen for a closed boundary; the tables are built anyway
        return obj
    contact, normal = found
    speed = min(WARM_UP_SPEED, striker.max_speed)
    velocity = (speed * math.cos(normal), speed * math.sin(normal))
    try:
        _, twist, _ = planar_outcome(surface, striker, at, contact, normal, velocity)
        surface.trajectory(*twist)
    except ValueError:   # a rehearsal the physics refuses has still built the tables
        pass
    return obj


class _Slide:
    """One slide in world coordinates, from ``t0`` on."""

    def __init__(self, obj, start: Pose2D, heading, speed, omega, t0):
        self.start, self.heading, self.t0 = start, heading, t0
        self.path = obj.trajectory(speed, omega)
        self.duration = float(self.path.t[-1])

    def state(self, t):
        """(pose, world velocity (vx, vy), ω, done) at time ``t``."""
        tau = t - self.t0
        path = self.path
        if tau >= self.duration:
            rest = pose_after_slide(self.start, self.heading, path.x[-1], path.theta[-1])
            return rest, (0.0, 0.0), 0.0, True
        tau = max(tau, 0.0)
        x, theta, v, w = (float(np.interp(tau, path.t, q))
                          for q in (path.x, path.theta, path.v, path.omega))
        pose = pose_after_slide(self.start, self.heading, x, theta)
        return pose, rotate((v, 0.0), self.heading), w, False


class _PlanarSlide:
    """One slide of a non-symmetric object, from its start-frame trajectory."""

    def __init__(self, obj, start: Pose2D, twist, t0):
        self.start, self.t0 = start, t0
        self.path = {k: np.asarray(v, dtype=float) for k, v in obj.trajectory(*twist).items()}
        self.duration = float(self.path['t'][-1])

    def state(self, t):
        """(pose, world velocity (vx, vy), ω, done) at time ``t``."""
        path, start = self.path, self.start
        tau = min(max(t - self.t0, 0.0), self.duration)
        done = t - self.t0 >= self.duration
        x, y, theta, vx, vy, w = (float(np.interp(tau, path['t'], path[k]))
                                  for k in ('x', 'y', 'theta', 'vx', 'vy', 'omega'))
        wx, wy = rotate((x, y), start.theta)
        pose = Pose2D(start.x + wx, start.y + wy, start.theta + theta)
        if done:
            return pose, (0.0, 0.0), 0.0, True
        return pose, rotate((vx, vy), start.theta), w, False


class SimulatedPuck:
    """
    An object on the table: strike it, advance time, read its state.

    ``obj`` (SlidingObject or PlanarObject) and ``striker`` are the *true* models; ``noise``
    (ErrorModel) draws per-strike errors (surface μ, striker speed and direction) from ``rng``.
    The models are warmed up (:func:`warm_up`) here and in :meth:`configure`.
    """

    def __init__(self, obj, striker, pose: Pose2D, noise=ErrorModel(), seed=0):
        self.obj = self.striker = self.noise = None
        self.configure(obj, striker, noise)
        self.rng = np.random.default_rng(seed)
        self.pose = pose
        self.velocity, self.omega = (0.0, 0.0), 0.0
        self.slide = None
        self.strikes = 0

    def configure(self, obj, striker, noise=None):
        """
        Take new true models (a slide under way goes on with the old ones); warm a new one up.

        ``noise`` None keeps the current error model.  The next strike costs no more than
        any other (:func:`warm_up`).
        """
        if obj is not self.obj:
            self.obj = warm_up(obj, striker)
        self.striker = striker
        if noise is not None:
            self.noise = noise

    @property
    def sliding(self):
        """Whether a slide is under way."""
        return self.slide is not None

    def inward_normal(self, contact):
        """
        Yaw [rad] of the inward normal at ``contact`` on the rim now; None off the rim.

        Within the impact's rim tolerance (5 % of R) the normal of a round object
        points at its centre.
        """
        if is_planar(self.obj):
            normal = getattr(self.obj, 'inward_normal', None)
            return normal and normal(self.pose, contact, RIM_TOLERANCE * self.obj.radius)
        dx, dy = self.pose.x - contact[0], self.pose.y - contact[1]
        if abs(math.hypot(dx, dy) - self.obj.radius) > RIM_TOLERANCE * self.obj.radius:
            return None
        return math.atan2(dy, dx)

    def teleport(self, pose: Pose2D):
        """Put the puck at ``pose``, at rest."""
        self.pose, self.slide, self.velocity, self.omega = pose, None, (0.0, 0.0), 0.0

    def strike(self, t, contact, velocity):
        """
        Hit the puck at time ``t``; returns (ImpactResult, slide duration) or raises ValueError.

        ``contact`` [m] and ``velocity`` [m/s] are world-frame; the striker meets the true
        object (its commanded orientation is the gate's to check).  Refused (ValueError with
        the reason) while sliding, off the rim, when the striker does not approach, or when
        the slide would overflow.
        """
        if self.sliding:
            raise ValueError('the puck is still sliding')
        friction_factor, scale, delta = self.noise.sample(self.rng)
        vel = rotate((scale * velocity[0], scale * velocity[1]), delta)
        surface = self.obj.with_friction(self.obj.friction * friction_factor)
        if is_planar(self.obj):   # its own Routh impact at the boundary normal (§4 generalised)
            # The striker meets the true boundary (the command was planned on a tracked pose)
            # at the point nearest the commanded contact, with the true normal there.
            found = self.obj.boundary_point(self.pose, contact, RIM_TOLERANCE * self.obj.radius)
            if found is None:
                raise ValueError("the contact is not on the object's boundary")
            # The impact depends on the striker's friction only; the slide on the surface's.
            hit, twist, _ = planar_outcome(surface, self.striker, self.pose, *found, vel)
            self.strikes += 1
            self.slide = _PlanarSlide(surface, self.pose, twist, t)
            return hit, self.slide.duration
        hit = impact(self.obj, self.striker, (self.pose.x, self.pose.y), contact, vel,
                     rim_tolerance=RIM_TOLERANCE * self.obj.radius)
        rest = surface.slide_full(hit.speed, hit.omega)
        if not all(math.isfinite(v) for v in (rest.distance, rest.rotation, rest.duration)):
            raise ValueError(f'striker speed {math.hypot(*vel):.3g} m/s overflows the slide')
        self.strikes += 1
        self.slide = _Slide(surface, self.pose, hit.heading, hit.speed, hit.omega, t)
        return hit, self.slide.duration

    def advance(self, t):
        """Bring the state to time ``t``; True when a slide ended just now."""
        if self.slide is None:
            return False
        self.pose, self.velocity, self.omega, done = self.slide.state(t)
        if done:
            self.slide = None
        return done
