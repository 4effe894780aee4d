"""
Several bodies on a table: play their slides, contacts and impacts from one set of strikes.

Between events every body follows its own exact slide (:meth:`~..body.Body.motion`, from its
own support and surface friction); an event is the first root of a gap between two outlines,
or between an outline and a cushion (:mod:`.events`); at an event the two bodies (or the body
and the cushion, of infinite mass) exchange the impulse of :func:`.contact.resolve`, and each
starts a new slide from its new twist.  Several contacts at one instant are resolved one at a
time, in the order (time, kind — objects before cushions —, names), each with the velocities
the previous one left: the documented order of a sequential-impulse model.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .contact import inverse_inertia, resolve
from .events import first_contact
from .gap import place, primitive_gap, wall_gap
from .table import Table
from .. import validate as check
from ..body import Body, Circle
from ..geometry import Pose2D, rotate

__all__ = ['Contact', 'Scene', 'SceneOutcome']

#: Overlap [m] tolerated between outlines placed in a scene (touching is allowed).
OVERLAP = 1e-9
#: Most events one simulation may play (a guard against a chattering resting contact).
MAX_EVENTS = 200
#: [m/s] Bodies touching with a smaller normal approach speed are not struck again: after a
#: perfectly plastic impact rounding leaves ~1e-19 m/s, which would repeat it forever.
APPROACH = 1e-9


@dataclass(frozen=True)
class Contact:
    """One impact: when, between what, where, along what, with what impulse (world frame)."""

    time: float        #: [s] since the strikes
    kind: str          #: 'object' | 'cushion'
    names: tuple       #: the two objects' names, or (object, cushion name)
    point: tuple       #: (x, y) [m]
    normal: tuple      #: unit normal from names[0] into names[1]
    impulse: tuple     #: (P_n, P_t) [N s] on names[1]


def _spin_radius(shape):
    """Return how far from the centre of mass a turn moves the primitive's boundary [m] per rad."""
    if isinstance(shape, Circle):
        return math.hypot(shape.x, shape.y)      # a disc turning about its own centre is still
    return float(np.max(np.hypot(shape.vertices[:, 0], shape.vertices[:, 1])))


class _Track:
    """One body's slide since its last event: start pose, start time and motion."""

    def __init__(self, body, pose):
        self.body, self.pose, self.t0, self.motion = body, pose, 0.0, None
        self.shapes = body.contact_shapes()
        # A boundary point moves at most |Δcentre| + r_spin |Δθ| ≤ (1 + r_spin/ρ) travel.
        self.spread = 1.0 + max(_spin_radius(sh) for sh in self.shapes) / math.sqrt(
            body.inertia / body.mass)
        self.version = 0
        self._at_rest = None

    @property
    def end(self):
        """Return the time [s] the current slide comes to rest (t0 when at rest)."""
        return self.t0 + (self.motion.duration if self.motion is not None else 0.0)

    def state(self, t):
        """Return ((x, y, θ) world pose, (vx, vy) world velocity, ω) at time ``t``."""
        p = self.pose
        if self.motion is None:
            return (p.x, p.y, p.theta), (0.0, 0.0), 0.0
        x, y, th, vx, vy, om = self.motion.state(t - self.t0)
        c, s = math.cos(p.theta), math.sin(p.theta)
        return ((p.x + c * x - s * y, p.y + s * x + c * y, p.theta + th),
                (c * vx - s * vy, s * vx + c * vy), om)

    def pose_at(self, t):
        """Return the world :class:`Pose2D` at time ``t``."""
        return Pose2D(*self.state(t)[0])

    def start(self, t, pose, velocity, omega):
        """Begin a new slide at ``t`` from ``pose`` with a world velocity and spin."""
        self.pose, self.t0 = pose, t
        twist = rotate(velocity, -pose.theta) + (omega,)
        moving = any(v != 0.0 for v in twist)
        self.motion = self.body.motion(*twist) if moving else None
        if self.motion is not None and self.motion.duration <= 0.0:
            self.motion = None
        self._at_rest = None
        self.version += 1

    def travel(self, a, b):
        """Return a bound [m] on how far any boundary point moves over [a, b]."""
        if self.motion is None:
            return 0.0
        m = self.motion
        return self.spread * (m.travel(b - self.t0) - m.travel(a - self.t0))

    def placed(self, t):
        """Return the contact primitives placed at the pose of time ``t``."""
        if self.motion is None or t >= self.end:
            if self._at_rest is None:
                self._at_rest = [place(sh, self.state(self.end)[0]) for sh in self.shapes]
            return self._at_rest
        pose = self.state(t)[0]
        return [place(sh, pose) for sh in self.shapes]


def _point_velocity(track, t, point):
    (x, y, _), (vx, vy), om = track.state(t)
    return vx - om * (point[1] - y), vy + om * (point[0] - x)


@dataclass
class SceneOutcome:
    """What a simulation did: every rest pose, every contact, and each body's slides."""

    poses: dict                                    #: name → rest :class:`Pose2D`
    events: list                                   #: time-ordered :class:`Contact`
    duration: float                                #: [s] until everything rests
    tracks: dict = field(default_factory=dict, repr=False)   #: name → [(t0, pose, motion)]

    def state_at(self, name, t):
        """Return (world :class:`Pose2D`, world velocity (vx, vy) [m/s], ω [rad/s]) at ``t``."""
        segments = self.tracks[name]
        for t0, pose, motion in reversed(segments):
            if t >= t0:
                if motion is None:
                    return pose, (0.0, 0.0), 0.0
                x, y, th, vx, vy, om = motion.state(t - t0)
                return pose.compose(Pose2D(x, y, th)), rotate((vx, vy), pose.theta), om
        return segments[0][1], (0.0, 0.0), 0.0

    def pose_at(self, name, t):
        """Return the world pose of ``name`` at time ``t`` [s] since the strikes."""
        return self.state_at(name, t)[0]


class Scene:
    """
    Bodies on a table: the world a planner strikes into.

    ``table`` a :class:`Table` (None: endless); ``restitution`` e ∈ [0, 1] and ``friction``
    μ ≥ 0 of object–object contacts.  :meth:`add` places bodies; :meth:`simulate` strikes
    some and plays everything to rest.
    """

    def __init__(self, table: Table = None, restitution=0.9, friction=0.1):
        if table is not None:
            check.instance('table', table, Table)
        self.table = table
        self.restitution = check.real('scene restitution', restitution, '', 0.0, 1.0)
        self.friction = check.nonnegative('scene friction', friction)
        self.bodies, self.poses = {}, {}

    @property
    def names(self):
        """Return the names of the bodies, in the order they were added."""
        return list(self.bodies)

    def add(self, name, body, pose: Pose2D):
        """Place ``body`` at ``pose`` as ``name``; ValueError on overlap or off the table."""
        if not isinstance(name, str) or not name:
            raise ValueError(f'a scene name must be a non-empty string; got {name!r}')
        if name in self.bodies:
            raise ValueError(f'a body named {name!r} is already in the scene')
        check.instance(f'body {name!r}', body, Body)
        check.instance(f'pose of {name!r}', pose, Pose2D)
        new = _Track(body, pose)
        for wall in self._walls():
            g = min(wall_gap(p, wall).gap for p in new.placed(0.0))
            if g < -OVERLAP:
                raise ValueError(f'{name!r} at ({pose.x:.4g}, {pose.y:.4g}) m lies {-g:.3g} m '
                                 f'beyond the table edge {wall.name}')
        for other, track in self._tracks().items():
            g = _pair_gap(new, track, 0.0).gap
            if g < -OVERLAP:
                raise ValueError(f'{name!r} overlaps {other!r} by {-g:.3g} m')
        self.bodies[name], self.poses[name] = body, pose

    def _walls(self):
        return self.table.walls if self.table is not None else ()

    def _tracks(self):
        return {name: _Track(self.bodies[name], self.poses[name]) for name in self.bodies}

    def simulate(self, velocities) -> SceneOutcome:
        """
        Strike: give bodies world-frame (vx [m/s], vy [m/s], ω [rad/s]) at t = 0, play to rest.

        ``velocities`` maps names to the velocity of the centre of mass and the spin just
        after the strike; the other bodies start at rest.  Returns a :class:`SceneOutcome`.
        """
        tracks = self._tracks()
        for name, vel in dict(velocities).items():
            if name not in tracks:
                raise ValueError(f'unknown body {name!r}; the scene holds {self.names}')
            try:
                vx, vy, om = vel
            except (TypeError, ValueError):
                raise ValueError(f'the velocity of {name!r} must be (vx, vy, omega); got '
                                 f'{vel!r}') from None
            vx, vy, om = (check.real(f'{name} {k}', v, u) for k, v, u in
                          (('vx', vx, 'm/s'), ('vy', vy, 'm/s'), ('omega', om, 'rad/s')))
            tracks[name].start(0.0, self.poses[name], (vx, vy), om)
        history = {name: [(0.0, tr.pose, tr.motion)] for name, tr in tracks.items()}
        events = self._play(tracks, history)
        poses = {name: tr.pose_at(tr.end) for name, tr in tracks.items()}
        duration = max([tr.end for tr in tracks.values()] + [0.0])
        return SceneOutcome(poses, events, duration, history)

    def _play(self, tracks, history):
        """Find and play events in time order until no contact is left; return them."""
        events, cache, t = [], {}, 0.0
        names = list(tracks)
        while len(events) < MAX_EVENTS:
            best = None
            for key, find in self._candidates(tracks, names):
                versions = tuple(tracks[n].version for n in key if n in tracks)
                hit = cache.get(key)
                if hit is None or hit[0] != versions:
                    hit = cache[key] = (versions, find(t))
                if hit[1] is not None:
                    rank = (hit[1], 0 if key[1] in tracks else 1, key)
                    best = rank if best is None or rank < best else best
            if best is None:
                return events
            t, _, key = best
            events.append(self._impact(tracks, key, t))
            for n in key:
                if n in tracks:
                    history[n].append((t, tracks[n].pose, tracks[n].motion))
        pairs = {}
        for event in events:
            pairs[event.names] = pairs.get(event.names, 0) + 1
        busiest = max(pairs, key=pairs.get)
        raise ValueError(f'more than {MAX_EVENTS} contacts in one simulation, {pairs[busiest]} of '
                         f'them between {" and ".join(busiest)}, the last at t = {t:.6g} s: a '
                         f'resting contact that chatters, or a strike too fast for this table')

    def _candidates(self, tracks, names):
        """Yield (key, search) for every pair that may meet: objects, then cushions."""
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                ta, tb = tracks[a], tracks[b]
                if ta.motion is None and tb.motion is None:
                    continue
                yield (a, b), lambda t, ta=ta, tb=tb: _pair_first(ta, tb, t)
        for a in names:
            for wall in self._walls():
                if tracks[a].motion is not None:
                    yield ((a, wall.name),
                           lambda t, ta=tracks[a], w=wall: _wall_first(ta, w, t))

    def _impact(self, tracks, key, t):
        """Play the impact of ``key`` at ``t``: new slides for the bodies; return the event."""
        a = tracks[key[0]]
        b = tracks.get(key[1])
        if b is None:
            wall = next(w for w in self._walls() if w.name == key[1])
            g = min((wall_gap(p, wall) for p in a.placed(t)), key=lambda x: x.gap)
            mu, e, kind = self.table.friction, self.table.restitution, 'cushion'
        else:
            g = _pair_gap(a, b, t)
            mu, e, kind = self.friction, self.restitution, 'object'
        (xa, ya, tha), va, wa = a.state(t)
        pa = Pose2D(xa, ya, tha)
        ra = (g.point[0] - xa, g.point[1] - ya)
        w = inverse_inertia(a.body.mass, a.body.inertia, ra)
        u = np.array(_point_velocity(a, t, g.point))
        if b is not None:
            (xb, yb, thb), vb, wb = b.state(t)
            pb = Pose2D(xb, yb, thb)
            rb = (g.point[0] - xb, g.point[1] - yb)
            w = w + inverse_inertia(b.body.mass, b.body.inertia, rb)
            u = u - np.array(_point_velocity(b, t, g.point))
        imp = resolve(w, u, g.normal, mu, e)
        px, py = imp.vector
        a.start(t, pa, (va[0] - px / a.body.mass, va[1] - py / a.body.mass),
                wa - (ra[0] * py - ra[1] * px) / a.body.inertia)
        if b is not None:
            b.start(t, pb, (vb[0] + px / b.body.mass, vb[1] + py / b.body.mass),
                    wb + (rb[0] * py - rb[1] * px) / b.body.inertia)
        return Contact(t, kind, key, g.point, g.normal, (imp.normal, imp.tangent))


def _pair_gap(ta, tb, t):
    """Return the least :class:`~.gap.Gap` between two tracked bodies at time ``t``."""
    return min((primitive_gap(p, q) for p in ta.placed(t) for q in tb.placed(t)),
               key=lambda g: g.gap)


def _pair_first(ta, tb, t):
    """Return the first contact time of two tracked bodies from ``t`` on, or None."""
    end = max(ta.end, tb.end)

    def approaching(tau):
        g = _pair_gap(ta, tb, tau)
        ua = _point_velocity(ta, tau, g.point)
        ub = _point_velocity(tb, tau, g.point)
        return (ua[0] - ub[0]) * g.normal[0] + (ua[1] - ub[1]) * g.normal[1] > APPROACH
    return first_contact(lambda tau: _pair_gap(ta, tb, tau).gap,
                         lambda lo, hi: ta.travel(lo, hi) + tb.travel(lo, hi), approaching, t, end)


def _wall_first(track, wall, t):
    """Return the first time from ``t`` on that a tracked body meets a cushion, or None."""
    def gap(tau):
        return min((wall_gap(p, wall) for p in track.placed(tau)), key=lambda x: x.gap)

    def approaching(tau):
        g = gap(tau)
        ux, uy = _point_velocity(track, tau, g.point)
        return ux * wall.normal[0] + uy * wall.normal[1] > APPROACH
    return first_contact(lambda tau: gap(tau).gap, track.travel, approaching, t, track.end)
