"""
The simulated puck: its own impact model and the exact slide, on a clock the caller owns.

The impulse comes from the body's own impact (:meth:`Body.strike`: friction cone, slip,
restitution) with the sim's own object, striker and noise, never from the planner's
intent; the slide is the dense output (:class:`Motion`) of the exact coupled trajectory
(:meth:`Body.trajectory_twist`).  Times are simulated seconds.

Everything the mechanics build lazily (a polygon's far-field wrench table, a
planar object's equivalent disc, a symmetric object's master trajectories) is
built by :func:`warm_up` when the puck gets its models, so a strike never pays
for it: the first strike of a barbell or polygon costs what any strike does.
"""
from __future__ import annotations

import math

import numpy as np

from ..mechanics import ErrorModel, Pose2D, rotate
from ..mechanics.body import Motion
from ..mechanics.scene import Scene

__all__ = ['SimulatedPuck', 'place_scene', 'warm_up']

RIM_TOLERANCE = 0.05   #: contacts this far off the rim (relative to R) still hit it
WARM_UP_SPEED = 0.5    #: [m/s] of the rehearsal strike (at most the striker's limit)
SAMPLES = 400          #: exact samples of a slide (Hermite dense output between them)
PUCK = 'puck'          #: the struck object's name in a scene


def warm_up(obj, striker):
    """
    Build what a strike of ``obj`` needs now rather than on the first strike; returns ``obj``.

    The body builds what it builds lazily (:meth:`Body.warm_up`: a symmetric object's master
    trajectories); then one off-centre strike is rehearsed (the impact and the whole slide)
    on a :meth:`Body.with_friction` copy, which builds once on ``obj`` and shares with every
    copy (the friction noise makes one per strike) what a non-symmetric object builds lazily:
    its far-field wrench table and equivalent disc.  Nothing is then left to build in a strike.
    """
    obj.warm_up()
    surface = obj.with_friction(obj.friction)
    at = Pose2D(0.0, 0.0, 0.0)
    found = obj.boundary_point(at, (-obj.radius, 0.3 * obj.radius), 2.0 * obj.radius)
    if found is None:   # cannot happen for a closed boundary; the tables are built anyway
        return obj
    contact, normal = found
    speed = min(WARM_UP_SPEED, striker.max_speed)
    velocity = (speed * math.cos(normal), speed * math.sin(normal))
    try:
        twist = surface.strike(striker, at, contact, normal, velocity).twist
        surface.trajectory_twist(*twist, n=SAMPLES)
    except (ValueError, ArithmeticError):   # a refused rehearsal has still built the tables
        pass
    return obj


class _Slide:
    """
    One slide in world coordinates, from ``t0`` on: the dense output of its exact samples.

    ``out`` is the strike's :class:`StrikeOutcome`: its rest pose and duration end the
    slide.  The samples are computed when a state within the slide is first asked for, so
    a slide that a faster-than-real-time clock passes over in one tick costs only its rest.
    """

    def __init__(self, obj, start: Pose2D, out, t0):
        self.obj, self.start, self.t0, self.out = obj, start, t0, out
        self.duration = out.duration
        self._motion = None

    @property
    def sampled(self):
        """Whether the samples of the slide have been computed."""
        return self._motion is not None

    def state(self, t):
        """(pose, world velocity (vx, vy), ω, done) at time ``t``."""
        if t - self.t0 >= self.duration:
            return self.out.rest, (0.0, 0.0), 0.0, True
        if self._motion is None:
            try:
                path = self.obj.trajectory_twist(*self.out.twist, n=SAMPLES)
            except (ValueError, ArithmeticError):
                # Its rest was computed, so this cannot happen; were it to, the slide ends
                # there at once rather than raising in the sim's tick.
                self.duration = t - self.t0
                return self.out.rest, (0.0, 0.0), 0.0, True
            self._motion = Motion(path, math.sqrt(self.obj.inertia / self.obj.mass))
        x, y, theta, vx, vy, w = self._motion.state(t - self.t0)
        return (self.start.compose(Pose2D(x, y, theta)), rotate((vx, vy), self.start.theta),
                w, False)


class _SceneSlide:
    """The slide of a whole scene after one strike, from ``t0`` on (:class:`SceneOutcome`)."""

    def __init__(self, outcome, t0):
        self.outcome, self.t0, self.duration = outcome, t0, outcome.duration

    def state(self, t, name=PUCK):
        """(pose, world velocity (vx, vy), ω, done) of ``name`` at time ``t``."""
        tau = t - self.t0
        pose, velocity, omega = self.outcome.state_at(name, tau)
        done = tau >= self.duration
        return pose, ((0.0, 0.0) if done else velocity), (0.0 if done else omega), done


def place_scene(table, restitution, friction, bodies):
    """
    Return a :class:`Scene` holding ``bodies`` ({name: (body, pose)}, in order) on ``table``.

    ValueError naming the body that overlaps another or lies off the table.
    """
    scene = Scene(table, restitution, friction)
    for name, (body, pose) in bodies.items():
        scene.add(name, body, pose)
    return scene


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
        self.last_struck = None    #: name of the object the last strike hit
        #: the table (None: endless) and the other objects {name: [body, pose]}; with either,
        #: a strike plays the whole scene (:class:`Scene`)
        self.table, self.neighbours = None, {}
        self.contact_restitution, self.contact_friction = 0.9, 0.1
        #: every contact played so far: (time [s], :class:`Contact`)
        self.contacts = []
        #: the neighbours' world velocity (vx, vy) [m/s] and spin [rad/s] now
        self.neighbour_motion = {}

    def set_surroundings(self, table, neighbours, restitution=0.9, friction=0.1):
        """
        Take the table, the neighbours and the object–object restitution and friction.

        ``table`` None is endless; ``neighbours`` maps names to (body, pose).  ValueError if
        anything overlaps or is off the table.
        """
        scene = place_scene(table, restitution, friction, {
            PUCK: (self.obj, self.pose),
            **{name: (warm_up(body, self.striker), pose) for name, (body, pose) in
               neighbours.items()}})
        self.table = table
        self.neighbours = {name: [scene.bodies[name], pose] for name, (_, pose) in
                           neighbours.items()}
        self.contact_restitution, self.contact_friction = restitution, friction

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

    @property
    def ends_at(self):
        """Time [s] (the sim's clock) at which the slide under way ends; None when none is."""
        return None if self.slide is None else self.slide.t0 + self.slide.duration

    def inward_normal(self, contact):
        """
        Yaw [rad] of the inward normal at ``contact`` on the struck object now; None off all.

        Within the impact's rim tolerance (5 % of R); the normal is the body's own
        (:meth:`Body.inward_normal`: through the centre for a round object).
        """
        found = self.struck(contact)
        return None if found is None else found[2][1]

    def struck(self, contact):
        """
        Return (name, body, (boundary point, normal yaw)) of the object the contact is on.

        The object whose boundary lies nearest ``contact``, within the rim tolerance of
        each (5 % of its R); None when the contact is on no object.  The puck is one of
        them, the neighbours the others: one striker serves the whole table.
        """
        best = None
        for name, body, pose in self._objects():
            found = body.boundary_point(pose, contact, RIM_TOLERANCE * body.radius)
            if found is None:
                continue
            gap = math.dist(found[0], contact)
            if best is None or gap < best[0]:
                best = (gap, name, body, found)
        return None if best is None else best[1:]

    def _objects(self):
        """Yield (name, body, pose) of every object on the table, the puck first."""
        yield PUCK, self.obj, self.pose
        for name, (body, pose) in self.neighbours.items():
            yield name, body, pose

    def state_of(self, name=PUCK):
        """Return (pose, world velocity (vx, vy) [m/s], ω [rad/s]) of the puck or a neighbour."""
        if name == PUCK:
            return self.pose, self.velocity, self.omega
        velocity, omega = self.neighbour_motion.get(name, ((0.0, 0.0), 0.0))
        return self.neighbours[name][1], velocity, omega

    def teleport(self, pose: Pose2D, name=PUCK):
        """
        Put the puck (or the neighbour ``name``) at ``pose``, at rest; ends a slide.

        ValueError, and nothing moves, when the object would lie off the table or on another
        (the check of :meth:`set_surroundings`; before, a later strike failed over it).
        """
        if name != PUCK and name not in self.neighbours:
            raise ValueError(f'no object named {name!r} on the table')
        if self.table is not None or self.neighbours:
            place_scene(self.table, self.contact_restitution, self.contact_friction,
                        {n: (body, pose if n == name else at) for n, body, at in self._objects()})
        if name == PUCK:
            self.pose = pose
        else:
            self.neighbours[name][1] = pose
            self.neighbour_motion.pop(name, None)
        self.slide, self.velocity, self.omega = None, (0.0, 0.0), 0.0

    def strike(self, t, contact, velocity):
        """
        Hit the object at ``contact`` at time ``t``; (ImpactResult, slide duration), or ValueError.

        ``contact`` [m] and ``velocity`` [m/s] are world-frame; the striker meets the true
        object whose boundary is nearest the contact (:meth:`struck`: the puck or a
        neighbour; its commanded orientation is the gate's to check).  Refused (ValueError
        with the reason) while anything slides, off every boundary, when the striker does not
        approach, or when the slide would overflow.
        """
        if self.sliding:
            raise ValueError('an object is still sliding')
        found = self.struck(contact)
        if found is None:
            raise ValueError("the contact is on no object's boundary")
        name, body, (point, normal) = found
        pose = self.state_of(name)[0]
        friction_factor, scale, delta = self.noise.sample(self.rng)
        vel = rotate((scale * velocity[0], scale * velocity[1]), delta)
        surface = body.with_friction(body.friction * friction_factor)
        # The striker meets the true boundary (the command was planned on a tracked pose) at
        # the point nearest the commanded contact, with the true normal there; the impact
        # depends on the striker's friction only, the slide on the surface's (§4).
        out = surface.strike(self.striker, pose, point, normal, vel)
        rest = (out.rest.x, out.rest.y, out.rest.theta, out.duration)
        if not all(math.isfinite(v) for v in rest):
            raise ValueError(f'striker speed {math.hypot(*vel):.3g} m/s overflows the slide')
        if self.table is None and not self.neighbours:
            self.slide = _Slide(surface, self.pose, out, t)
        else:
            self.slide = self._play_scene(t, name, out.hit, friction_factor)
        self.strikes += 1
        self.last_struck = name
        return out.hit, self.slide.duration

    def _play_scene(self, t, name, hit, friction_factor):
        """Play a strike of ``name`` through the whole scene (each object on the drawn surface)."""
        scene = place_scene(self.table, self.contact_restitution, self.contact_friction, {
            other: (body.with_friction(body.friction * friction_factor), pose)
            for other, body, pose in self._objects()})
        outcome = scene.simulate({name: (hit.velocity[0], hit.velocity[1], hit.omega)})
        self.contacts += [(t + c.time, c) for c in outcome.events]
        return _SceneSlide(outcome, t)

    def advance(self, t):
        """Bring the state to time ``t``; True when a slide ended just now."""
        if self.slide is None:
            return False
        self.pose, self.velocity, self.omega, done = self.slide.state(t)
        if isinstance(self.slide, _SceneSlide):
            for name, entry in self.neighbours.items():
                entry[1], velocity, omega, _ = self.slide.state(t, name)
                self.neighbour_motion[name] = (velocity, omega)
        if done:
            self.slide = None
        return done
