"""
Whether a strike keeps clear: of the table's edges, of every other object, for the striker too.

A strike is accepted only if the object's predicted path *and its error region* stay on the
table and clear every other object by a margin, the striker's head (a disc) can approach the
contact without touching anything, and the contact lies within the striker's reach.  The
error region of a path is swept by the slides of the error model's extreme draws: the
corners of its box (surface μ, striker speed, striker direction) and the nominal, each
struck and slid by the object's own models (:meth:`~..body.Body.strike`), and the object's
contact outline placed along each of them.  World frame REP-103, SI units.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import itertools
import math

import numpy as np

from .gap import place, primitive_gap, signed_distance
from .table import Table
from .. import validate as check
from ..body import Body, Circle
from ..geometry import Pose2D, rotate

__all__ = ['World', 'Verdict', 'error_paths', 'check_approach', 'check_strike', 'densify',
           'inside_polygon', 'path_clearance']

#: Samples along each swept path (the outline is placed at each).
PATH_SAMPLES = 40


@dataclass(frozen=True)
class World:
    """
    What surrounds the object a planner moves.

    ``table`` a :class:`Table` or None (endless); ``neighbours`` maps names to (body, world
    :class:`Pose2D`) of the objects that must stay where they are; ``striker_radius`` [m] of
    the striker's head; ``reach`` a world polygon ((x, y), …) of the contact points the
    striker can reach, or None (everywhere); ``margin`` [m] kept from everything;
    ``restitution`` e ∈ [0, 1] and ``friction`` μ of the contacts between objects (what a
    carom plays, :mod:`.shots`); ``placed`` the names of the neighbours already at their
    goals, which no carom may strike as its cue; ``contact_errors`` ((Δe, Δμ) of the
    cushions, (Δe, Δμ) between objects) how far either way the true contact parameters may
    lie (a learnt table's, at the planner's confidence): a shot's bounds are played there too;
    ``goals`` maps the names of neighbours whose own goals are still to be reached to those
    goal poses (what the user asked for them): a carom's cue may not come to rest on another's,
    and one with a goal of its own must rest where the striker can reach it again.
    """

    table: Table = None
    neighbours: dict = None
    striker_radius: float = 0.02
    reach: tuple = None
    margin: float = 0.005
    restitution: float = 0.9
    friction: float = 0.1
    placed: frozenset = frozenset()
    contact_errors: tuple = ((0.0, 0.0), (0.0, 0.0))
    goals: dict = None

    def __post_init__(self):
        # Every field is checked here: a bad one used to surface deep in a plan, or not at all
        # (a negative margin planned a strike straight through a neighbour).
        if self.table is not None:
            check.instance('table', self.table, Table)
        for name, (body, pose) in _named_pairs('neighbours', self.neighbours):
            check.instance(f'neighbour {name!r}', body, Body)
            check.instance(f'pose of neighbour {name!r}', pose, Pose2D)
        check.positive('striker_radius', self.striker_radius, 'm')
        if self.reach is not None:
            if isinstance(self.reach, (str, bytes)):
                raise TypeError(f'reach must be a polygon ((x, y), …) [m]; got {self.reach!r}')
            for k, point in enumerate(self.reach):
                check.point(f'reach vertex {k}', point)
        check.nonnegative('margin', self.margin, 'm')
        check.real('restitution', self.restitution, '', 0.0, 1.0)
        check.nonnegative('friction', self.friction)
        if isinstance(self.placed, (str, bytes)) or not all(
                isinstance(n, str) for n in self.placed):
            raise TypeError(f'placed must be a set of neighbour names; got {self.placed!r}')
        try:
            (de_c, dm_c), (de_o, dm_o) = self.contact_errors
        except (TypeError, ValueError):
            raise TypeError('contact_errors must be ((Δe, Δμ) of the cushions, (Δe, Δμ) between '
                            f'objects); got {self.contact_errors!r}') from None
        for what, value in (('cushion Δe', de_c), ('cushion Δμ', dm_c), ('object Δe', de_o),
                            ('object Δμ', dm_o)):
            check.nonnegative(f'contact_errors {what}', value)
        for name, pose in _named_pairs('goals', self.goals, pairs=False):
            check.instance(f'goal of neighbour {name!r}', pose, Pose2D)

    def with_contacts(self, cushion, objects, errors=((0.0, 0.0), (0.0, 0.0))):
        """
        Return this world with other contact parameters: (e, μ) of ``cushion`` and ``objects``.

        ``errors`` becomes :attr:`contact_errors`.  Without a table the cushions' are moot.
        """
        table = self.table if self.table is None else replace(
            self.table, restitution=cushion[0], friction=cushion[1])
        return replace(self, table=table, restitution=objects[0], friction=objects[1],
                       contact_errors=tuple(tuple(float(v) for v in pair) for pair in errors))

    @property
    def empty(self):
        """Whether nothing surrounds the object (free space, a striker that reaches all)."""
        return self.table is None and not self.neighbours and self.reach is None

    def placed_neighbours(self):
        """Yield (name, [placed primitives]) of every neighbour."""
        for name, (body, pose) in (self.neighbours or {}).items():
            yield name, [place(sh, pose) for sh in body.contact_shapes()]


def _named_pairs(field, mapping, pairs=True):
    """Yield the items of a World field that maps names to (body, pose) or to a pose."""
    if mapping is None:
        return
    if not hasattr(mapping, 'items'):
        raise TypeError(f'{field} must map names to {"(body, pose)" if pairs else "poses"}; '
                        f'got {type(mapping).__name__}')
    for name, value in mapping.items():
        if pairs:
            if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') \
                    or len(value) != 2:
                raise TypeError(f'{field}[{name!r}] must be (body, Pose2D); got {value!r}')
        yield name, value


@dataclass(frozen=True)
class Verdict:
    """Whether a strike keeps clear, and if not what blocks it (``reason``)."""

    clear: bool
    reason: str = ''          #: 'blocked by <name>' | 'out of reach' | 'against the cushion' | …
    blocker: str = ''         #: the neighbour or cushion in the way ('' if none)
    clearance: float = math.inf   #: [m] least gap of the swept region to anything


def inside_polygon(polygon, x, y):
    """Whether the world point (x, y) lies inside ``polygon`` (even–odd rule)."""
    inside = False
    pts = list(polygon)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def error_paths(obj: Body, striker, plan, model, n=PATH_SAMPLES):
    """
    Return the world poses (list of (n × 3) arrays) swept by the plan's slide under ``model``.

    The nominal slide and those of the corners of the model's error box (μ × (1 ± f), speed ×
    (1 ± s), direction ± δ); a corner whose strike misses the object is left out.
    """
    box = model.box()
    corners = [(1.0, 1.0, 0.0)] + [
        (1.0 + fs * box.friction_spread, 1.0 + ss * box.speed_error, ds * box.direction_error)
        for fs, ss, ds in itertools.product((-1, 1), repeat=3)]
    seen, out = set(), []
    for corner in corners:
        if corner in seen:
            continue
        seen.add(corner)
        path = _draw_path(obj, striker, plan, *corner, n)
        if path is not None:
            out.append(path)
    return out


def densify(path, spacing):
    """
    Return (n × 3) poses along ``path`` no further than ``spacing`` [m] apart.

    Linear between the samples (a slide's samples are dense in its log-speed, not in its
    distance: the first may already be a third of the way).
    """
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        steps = int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / spacing))
        if steps > 1:
            u = np.linspace(0.0, 1.0, steps + 1)[1:, None]
            out.append(a + u * (b - a))
        else:
            out.append(b[None, :])
    return np.vstack(out)


def _draw_path(obj, striker, plan, friction_factor, speed_factor, delta, n):
    vx, vy = rotate(plan.strike.velocity, delta)
    try:
        hit = obj.strike(striker, plan.start, plan.strike.contact, plan.strike.heading,
                         (speed_factor * vx, speed_factor * vy))
    except ValueError:
        return None
    surface = obj if friction_factor == 1.0 else obj.with_friction(obj.friction *
                                                                   friction_factor)
    _, x, y, th = surface.world_path(plan.start, hit.twist, n=n)
    return np.column_stack((x, y, th))


def _sweep(shapes, poses):
    """
    Return the primitives placed along (n × 3) ``poses``, one entry per primitive.

    Each is ('circle', centres n × 1 × 2, r) or ('polygon', vertices n × k × 2, 0).
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    out = []
    for sh in shapes:
        if isinstance(sh, Circle):
            pts = np.array([[sh.x, sh.y]])
            kind, r = 'circle', sh.r
        else:
            pts, kind, r = sh.vertices, 'polygon', 0.0
        x = poses[:, :1] + c * pts[None, :, 0] - s * pts[None, :, 1]
        y = poses[:, 1:2] + s * pts[None, :, 0] + c * pts[None, :, 1]
        out.append((kind, np.stack((x, y), axis=-1), r))
    return out


def _swept_gap(swept, prim):
    """Return the least gap [m] of swept primitives to one placed primitive."""
    best = math.inf
    for kind, pts, r in swept:
        kb, geom, rb = prim
        if kind == 'circle' and kb == 'circle':
            d = np.hypot(pts[:, 0, 0] - geom[0], pts[:, 0, 1] - geom[1]) - r - rb
            best = min(best, float(np.min(d)))
        elif kb == 'circle':             # polygon vertices and edges against a circle
            sd = [signed_distance(v, [geom])[0][0] for v in pts]
            best = min(best, float(np.min(sd)) - rb)
        else:                            # any placed shape against a polygon: pose by pose
            for k in range(pts.shape[0]):
                mine = ('circle', tuple(pts[k, 0]), r) if kind == 'circle' else \
                    ('polygon', pts[k], 0.0)
                best = min(best, primitive_gap(mine, prim).gap)
    return best


def _least_gap(shapes, poses, others):
    """Return (gap, name) of the least gap of ``shapes`` placed along ``poses`` to ``others``."""
    swept = _sweep(shapes, poses)
    best = (math.inf, '')
    for name, prims in others:
        g = min(_swept_gap(swept, q) for q in prims)
        if g < best[0]:
            best = (g, name)
    return best


def _table_gap(shapes, poses, table):
    """Return (gap, wall name) of the least gap of the placed shapes to the cushions."""
    best = (math.inf, '')
    for kind, pts, r in _sweep(shapes, poses):
        flat = pts.reshape(-1, 2)
        for wall in table.walls:
            g = float(np.min(wall.gap(flat))) - r
            if g < best[0]:
                best = (g, wall.name)
    return best


def check_approach(world, plan):
    """
    Return a :class:`Verdict` on the striker's approach to the plan's contact.

    'out of reach' (the contact outside ``world.reach``), 'against the cushion' (the head
    cannot come in from the open side) or 'no free approach: blocked by <name>'.
    """
    cx, cy = plan.strike.contact
    if world.reach is not None and not inside_polygon(world.reach, cx, cy):
        return Verdict(False, 'out of reach', 'reach')
    r = world.striker_radius
    h = plan.strike.heading
    # The head touches the contact from outside, centred r back along the inward normal;
    # it comes in along its velocity from 3 radii further back.
    speed = math.hypot(*plan.strike.velocity)
    ux, uy = ((plan.strike.velocity[0] / speed, plan.strike.velocity[1] / speed) if speed > 0
              else (math.cos(h), math.sin(h)))
    hx, hy = cx - r * math.cos(h), cy - r * math.sin(h)
    head = [(hx - k * r * ux, hy - k * r * uy, 0.0) for k in np.linspace(0.0, 3.0, 7)]
    disc = (Circle(0.0, 0.0, r),)
    if world.table is not None:
        g, wall = _table_gap(disc, head, world.table)
        if g < 0.0:
            return Verdict(False, 'against the cushion', wall, g)
    g, name = _least_gap(disc, head, list(world.placed_neighbours()))
    if g < world.margin:
        return Verdict(False, f'no free approach: blocked by {name}', name, g)
    return Verdict(True, clearance=g)


def check_strike(obj: Body, striker, plan, model, world: World) -> Verdict:
    """
    Return whether ``plan`` keeps clear of everything in ``world`` under ``model``.

    Reasons, in the order checked: 'out of reach', 'against the cushion' (the striker cannot
    reach the contact from the open side), 'no free approach: blocked by <name>', 'leaves the
    table' (the swept region crosses a cushion), 'blocked by <name>' (it comes within the
    margin of a neighbour).
    """
    approach = check_approach(world, plan)
    if not approach.clear:
        return approach
    shapes = obj.contact_shapes()
    # Poses at most h apart sweep the outline to within h/2 (a turn moves it by less than
    # its radius times the turn between samples, which the slides keep small).
    h = 0.25 * min(obj.radius, world.striker_radius)
    paths = [densify(path, h) for path in error_paths(obj, striker, plan, model)]
    poses = np.vstack(paths)
    least = approach.clearance
    if world.table is not None:
        g, wall = _table_gap(shapes, poses, world.table)
        if g < world.margin + 0.5 * h:
            return Verdict(False, f'leaves the table at {wall}', wall, g)
        least = min(least, g)
    g, name = _least_gap(shapes, poses, list(world.placed_neighbours()))
    if g < world.margin + 0.5 * h:
        return Verdict(False, f'blocked by {name}', name, g)
    return Verdict(True, clearance=min(least, g))


def path_clearance(obj: Body, poses, world: World):
    """Return (gap [m], name) of the least gap of ``obj`` along (n × 3) poses to the neighbours."""
    return _least_gap(obj.contact_shapes(), poses, list(world.placed_neighbours()))


def check_start(obj: Body, pose: Pose2D, world: World):
    """Return the least gap [m] of the object at ``pose`` to the cushions and neighbours."""
    shapes = obj.contact_shapes()
    least = _least_gap(shapes, [tuple(pose)], list(world.placed_neighbours()))[0]
    if world.table is not None:
        least = min(least, _table_gap(shapes, [tuple(pose)], world.table)[0])
    return least
