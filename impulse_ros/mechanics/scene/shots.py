"""
Bank shots and caroms: strikes whose object meets a cushion, or another object, on its way.

The paper's last open question (§6) is whether striking one object with another adds
anything.  Here both are inverse problems solved through the scene's exact simulation
(:meth:`.scene.Scene.simulate`): the unknown is the world twist ξ = (vx, vy, ω) the striker
gives the struck body, the equations say where the body sent to the goal comes to rest.

- A *bank shot* strikes the object itself; it meets one or two cushions (Routh's impact
  with the cushion's friction and restitution changes both its velocity and its spin,
  :mod:`.contact`) and slides on to the goal.
- A *carom* strikes a *cue* object; the cue slides to contact (decelerating, its spin
  decaying), strikes the target (the objects' friction and restitution) and the target
  slides to the goal; the cue must come to rest clear of everything.

The map ξ ↦ rest pose is smooth while the contacts played stay the same, so a damped Newton
method with a finite-difference Jacobian solves it from a geometric seed (the goal mirrored
in the cushions; the cue aimed at the "ghost" pose touching the target).  Position is
solved exactly; the rotation as nearly as the contacts allow (Gauss–Newton in the null
space of the position equations): a carom can only turn the target through the friction of
the contact, so not every orientation is reachable.  Of the solutions the striker can give
(:meth:`~..body.Body.strike_for_twist`), the least kinetic energy is kept.

Error bounds are carried through the chain by playing the corners of the error model's box
(surface μ, striker speed and direction), and of what is not known of the contacts' e and μ
(:attr:`~.clearance.World.contact_errors`), through the same simulation: sampled, not proved.
World frame REP-103, SI units.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import itertools
import math

import numpy as np

from .clearance import check_approach, inside_polygon, path_clearance, Verdict, World
from .scene import Scene
from .table import Table
from .. import validate as check
from ..errors import ErrorBounds
from ..geometry import Pose2D, rotate, segment_distance, wrap_angle
from ..striker import InfeasibleStrike
from ..symmetric.strategy import StrikePlan

__all__ = ['Shot', 'ShotRefused', 'bank_shot', 'carom', 'shot_bounds', 'cushion_orders',
           'plan_bank_shots', 'plan_caroms', 'play_shot', 'play_strike', 'solve_twist',
           'spin_limit', 'strikeable', 'unplanned']

#: [m] position residual at which the Newton iteration stops.
POSITION_TOL = 1e-10
#: Newton iterations at most, and simulations at most per solve (a polygon's slide with a
#: high spin costs tens of milliseconds to play).
MAX_ITER = 25
MAX_SIMULATIONS = 120
#: Smallest fraction of the full Newton step the line search tries (the rotation a contact
#: gives can be steep in the spin: a carom's friction saturates at the slightest slip), and of
#: the fall-back steps (position alone; position with the spin held).
MIN_STEP = 2.0 ** -12
MIN_FALLBACK_STEP = 2.0 ** -5
#: Finite-difference steps of the Jacobian: [m/s] in each velocity, and in the spin's share
#: s ∈ [−1, 1] of its bound (coarser: a slide's spin is tabulated in ω/v, flat on fine scales).
FD_STEPS = (1e-6, 1e-6, 1e-4)
#: The most a carom may cut the target (angle between the cue's path and the contact normal):
#: past it the target takes a vanishing share of the cue's momentum.
MAX_CUT = math.radians(75.0)
#: Rotation branches tried per contact order: the nearest turn each way.
TURNS = (0, 1, -1)


class ShotRefused(ValueError):
    """
    No bank shot or carom of the kind asked reaches the goal; the message says why.

    ``turning`` says whether another rotation branch might do: the rotation missed, or the
    striker cannot give the strike (another turn changes how the cushion's friction turns
    the rebound, so it may need less speed), rather than the contacts.
    """

    def __init__(self, message, turning=False):
        super().__init__(message)
        self.turning = turning


@dataclass(frozen=True)
class Shot:
    """One planned bank shot or carom and what the scene predicts it does."""

    mode: str            #: 'bank' | 'carom'
    struck: str          #: the body the striker hits (the target for a bank shot)
    target: str          #: the body sent to the goal
    plan: StrikePlan     #: the strike on ``struck``: its start, predicted rest and strike
    contacts: tuple      #: what the struck body meets, in order (cushion or body names)
    rests: dict          #: name → predicted rest :class:`Pose2D` of every body that moves
    goal: Pose2D         #: the goal of ``target``
    energy: float        #: [J] kinetic energy the strike gives

    @property
    def residual(self):
        """Return (position [m], |angle| [rad]) of the predicted rest from the goal."""
        p = self.rests[self.target]
        return (math.hypot(p.x - self.goal.x, p.y - self.goal.y),
                abs(wrap_angle(p.theta - self.goal.theta)))


def cushion_orders(table: Table, most=2):
    """Return the cushion sequences a bank shot may play: each cushion, then ordered pairs."""
    names = [w.name for w in table.walls]
    out = [(n,) for n in names]
    if most >= 2:
        out += list(itertools.permutations(names, 2))
    return out


# -- the scenes the inverse is solved in ---------------------------------------------------------
def _scene(world: World, bodies, others=None):
    """
    Return a :class:`Scene` of ``world``'s table holding ``bodies`` {name: (body, pose)}.

    Raises :class:`ShotRefused` when they overlap or lie off the table (a scene cannot
    play them: tracked poses a hair into each other, or a cushion).  Of ``others`` (the
    bodies a shot must not touch) those that cannot be placed so are left out: the
    clearance kept from them (:func:`~.clearance.path_clearance`) still holds the shot.
    """
    scene = Scene(world.table, world.restitution, world.friction)
    try:
        for name, (body, pose) in bodies.items():
            scene.add(name, body, pose)
    except ValueError as exc:
        raise ShotRefused(f'the scene cannot be played: {exc}') from None
    for name, (body, pose) in (others or {}).items():
        try:
            scene.add(name, body, pose)
        except ValueError:
            continue
    return scene


def _played(outcome):
    """Return what the scene played: ((kind, names), …) in order."""
    return tuple((c.kind, tuple(c.names)) for c in outcome.events)


def strikeable(body, striker, xi):
    """
    Whether one strike could give ``body`` the world twist ``xi`` at all (a necessary bound).

    The object's speed is at most (1 + e) √(1 + μ_s²) times the striker's (its impulse lies
    in the friction cone, its normal part (1 + e) times the approach); the spin at most
    :func:`spin_limit` times it.
    """
    speed = math.hypot(xi[0], xi[1])
    limit = spin_limit(body, striker)
    return speed <= 1.01 * _top_speed(striker) and abs(xi[2]) <= (1.0 + 1e-9) * limit * speed


def _top_speed(striker):
    """Return the most speed [m/s] one strike gives an object: (1 + e) √(1 + μ_s²) V_max."""
    return (1.0 + striker.restitution) * math.hypot(1.0, striker.friction) * striker.max_speed


def spin_limit(body, striker):
    """
    Return L [1/m] with |ω| ≤ L |v| for every twist a strike gives (:func:`strikeable`).

    The friction cone's limit over R where one holds for every contact (eq. 38,
    :meth:`~..body.Body.cone_limit`), else R / ρ² (the impulse M v acts at most R from the
    centre of mass).
    """
    cone = body.cone_limit(striker)
    if cone is not None:
        return cone / body.radius
    return body.mass * body.radius / body.inertia


class _Planned:
    """
    The contacts a shot must play, as a test of what a scene played.

    ``played`` first, in order; after them only a carom's ``cue`` meeting cushions (it does
    not change where the target rests).
    """

    def __init__(self, played, cue=None):
        self.played, self.cue = tuple(played), cue

    def __call__(self, played):
        n = len(self.played)
        return tuple(played[:n]) == self.played and all(
            self.cue is not None and kind == 'cushion' and names[0] == self.cue
            for kind, names in played[n:])

    def __str__(self):
        return ', '.join('/'.join(names) for _, names in self.played)


def _forward(scene, struck, target, planned, striker):
    """
    Return ξ ↦ (x, y, θ) of the target's rest, or None.

    None when the twist is not :func:`strikeable` or other contacts than ``planned`` (a
    :class:`_Planned`) are played.
    """
    body = scene.bodies[struck]

    def rest(xi):
        if not strikeable(body, striker, xi):
            return None
        try:
            out = scene.simulate({struck: tuple(float(v) for v in xi)})
        except ValueError:                 # a resting contact that chatters: not this shot
            return None
        if not planned(_played(out)):
            return None
        p = out.poses[target]
        return np.array([p.x, p.y, p.theta])
    return rest


# -- the inverse: damped Newton, position exact, rotation in the null space ----------------------
def _jacobian(forward, xi, f0):
    """Return the 3 × 3 finite-difference Jacobian of ``forward`` at ``xi`` (None if it fails)."""
    cols = []
    for j in range(3):
        h = FD_STEPS[j] * max(1.0, abs(xi[j]))
        for sign in (1.0, -1.0):
            step = np.array(xi, dtype=float)
            step[j] += sign * h
            f = forward(step)
            if f is not None:
                cols.append(sign * (f - f0) / h)
                break
        else:
            return None
    return np.column_stack(cols)


def _newton_steps(jac, r):
    """
    Return the steps to try: position and rotation, position alone, position by velocity.

    The first is least-norm for the position rows and, in their null space, least squares
    for the rotation; the second the least-norm position step; the third solves the position
    rows by the velocity alone (for a spin held at its bound while the rotation asked lies
    beyond what the contacts can give).
    """
    jp = jac[:2]
    dp = -np.linalg.pinv(jp) @ r[:2]
    held = np.zeros(3)
    held[:2] = -np.linalg.lstsq(jp[:, :2], r[:2], rcond=None)[0]
    null = np.cross(jp[0], jp[1])
    norm = np.linalg.norm(null)
    along = float(jac[2] @ null) / norm if norm > 0.0 else 0.0
    if abs(along) < 1e-12:
        return dp, held
    return dp - null / norm * (r[2] + float(jac[2] @ dp)) / along, dp, held


def _line_search(forward, u, step, better, least):
    """
    Return (u, f) of the longest of the halved, projected steps ``better`` accepts, or None.

    Halved down to a fraction ``least`` of the step.
    """
    lam = 1.0
    while lam > least:
        trial = u + lam * step
        trial[2] = min(max(trial[2], -1.0), 1.0)
        f = forward(trial)
        if f is not None and better(f):
            return trial, f
        lam *= 0.5
    return None


def solve_twist(forward, seed, goal_xyt, rho, limit, rotation=True):
    """
    Return (ξ, residual (x, y, θ)) solving ``forward(ξ) = goal``, or None.

    ``forward`` maps a world twist ξ = (vx, vy, ω) to the rest (x [m], y [m], θ [rad]) or
    None (the planned contacts are not played); ``rho`` [m] weighs rotation against position
    in the merit; ``limit`` [1/m] bounds |ω| ≤ limit |v| (what a strike can give,
    :func:`strikeable`).  The unknowns are (vx, vy, s) with ω = s limit |v|, s ∈ [−1, 1]:
    projected, damped Newton steps (:func:`_newton_steps`) until the residual is below
    :data:`POSITION_TOL`, no step improves, or :data:`MAX_SIMULATIONS` are spent.  Without
    ``rotation`` the orientation is left free (the position steps alone).
    """
    def twist(u):
        return np.array([u[0], u[1], u[2] * limit * math.hypot(u[0], u[1])])

    spent = [0]

    def rest(u):
        spent[0] += 1
        return forward(twist(u)) if spent[0] <= MAX_SIMULATIONS else None
    seed = np.asarray(seed, dtype=float)
    speed = math.hypot(seed[0], seed[1])
    s0 = seed[2] / (limit * speed) if speed > 0.0 and limit > 0.0 else 0.0
    u = np.array([seed[0], seed[1], min(max(s0, -1.0), 1.0)])
    f = rest(u)
    if f is None:
        return None
    goal = np.asarray(goal_xyt, dtype=float)

    def position(g):
        return math.hypot(g[0] - goal[0], g[1] - goal[1])

    def merit(g):
        return position(g) + (rho * abs(g[2] - goal[2]) if rotation else 0.0)
    for _ in range(MAX_ITER):
        if position(f) < POSITION_TOL and (abs(f[2] - goal[2]) < POSITION_TOL / rho
                                           or not rotation):
            break
        jac = _jacobian(rest, u, f)
        if jac is None:
            return None
        tests = ((lambda g, m=merit(f): merit(g) < m, MIN_STEP),) + \
            ((lambda g, p=position(f): position(g) < p, MIN_FALLBACK_STEP),) * 2
        steps = _newton_steps(jac, f - goal)[0 if rotation else -2:]
        found = next(filter(None, (_line_search(rest, u, st, *ok)
                                   for st, ok in zip(steps, tests[-len(steps):]))), None)
        if found is None:
            break                                  # no step improves: the best reachable
        u, f = found
    return twist(u), f - goal


# -- seeds ---------------------------------------------------------------------------------------
def _mirror(point, wall, inset):
    """Return ``point`` mirrored in the line a body centre touches ``wall`` on (``inset`` in)."""
    o = np.asarray(wall.normal)
    c = wall.offset - inset
    p = np.asarray(point, dtype=float)
    return p - 2.0 * (o @ p - c) * o


def _inset(body, wall, pose):
    """Return how far in from ``wall`` the body's centre lies when it touches it at ``pose``."""
    o = np.asarray(wall.normal)
    ring = np.asarray(body.outline(64), dtype=float)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    reach = ring @ np.array([[c, s], [-s, c]])
    return float(np.max(reach @ o))


def _unfolded_path(start, goal, walls, insets, table):
    """
    Return the straight path unfolded in ``walls`` (in order): its corners, or None.

    The goal mirrored in the walls, last first, is the unfolded goal; the path from the
    start toward it must cross each wall's line (where a centre touches it, ``insets`` in)
    ahead of it and between the other cushions, and then turn toward the next image.
    Returns [start, hit, …, goal] (world points [m]) or None when it cannot.
    """
    images = [np.array([goal.x, goal.y])]
    for wall, inset in zip(reversed(walls), reversed(insets)):
        images.append(_mirror(images[-1], wall, inset))
    p, m = np.array([start.x, start.y]), len(walls)
    corners = [p]
    for k, (wall, inset) in enumerate(zip(walls, insets)):
        o, d = np.asarray(wall.normal), images[m - k] - p
        if o @ d <= 0.0:
            return None
        t = (wall.offset - inset - o @ p) / (o @ d)
        if not 0.0 < t < 1.0:
            return None
        p = p + t * d
        if any(float(other.gap([p])[0]) < 0.0 for other in table.walls
               if other.name != wall.name):
            return None
        corners.append(p)
    return corners + [images[0]]


def _path_blocked(corners, obj, world):
    """Whether a neighbour's bounding disc overlaps the unfolded path (no use solving it)."""
    for body, pose in (world.neighbours or {}).values():
        room = max(body.radius, obj.radius)
        for a, b in zip(corners, corners[1:]):
            if segment_distance((pose.x, pose.y), a, b) < room:
                return True
    return False


def _bank_seed(obj, start, goal, walls, table, rotation):
    """Return a seed world twist for a bank off ``walls`` (in order), or None if it cannot be."""
    insets = [_inset(obj, wall, goal) for wall in walls]
    corners = _unfolded_path(start, goal, walls, insets, table)
    if corners is None:
        return None
    point = np.array([goal.x, goal.y])
    for wall, inset in zip(reversed(walls), reversed(insets)):
        point = _mirror(point, wall, inset)
    d = point - np.array([start.x, start.y])
    length = float(np.hypot(*d))
    heading = math.atan2(d[1], d[0])
    local = rotate((length * math.cos(heading), length * math.sin(heading)), -start.theta)
    try:
        vx, vy, om = obj.inverse_twist(local[0], local[1], rotation)
    except ValueError:
        return None
    # Each cushion keeps e of the normal speed: aim a little harder than the unfolded slide.
    e = table.restitution
    boost = min(1.0 / math.sqrt(e), 2.0) ** len(walls) if e > 0.0 else 2.0 ** len(walls)
    wx, wy = rotate((vx, vy), start.theta)
    return np.array([boost * wx, boost * wy, om])


def _strikeable_seed(body, striker, seed):
    """Return ``seed`` scaled into what a strike can give (:func:`strikeable`)."""
    speed = math.hypot(seed[0], seed[1])
    top = 0.99 * _top_speed(striker)
    out = np.array(seed, dtype=float)
    if speed > top:
        out[:2] *= top / speed
        speed = top
    limit = spin_limit(body, striker) * speed
    out[2] = min(max(out[2], -limit), limit)
    return out


def _bank_contacts(scene, name, seed, cushions, striker):
    """
    Return the contacts the seed plays if they are ``cushions`` in order, else None.

    A cushion met several times running counts once: a polygon's corners strike it one
    after another.  The Newton iteration then holds the seed's contacts.
    """
    if not strikeable(scene.bodies[name], striker, seed):
        return None
    played = _played(scene.simulate({name: tuple(seed)}))
    if any(kind != 'cushion' for kind, _ in played):
        return None
    met = [names[1] for _, names in played]
    runs = [c for i, c in enumerate(met) if i == 0 or met[i - 1] != c]
    return played if tuple(runs) == tuple(cushions) else None


def _carom_seed(cue, cue_start, target, start, goal, restitution):
    """Return a seed world twist for the cue to send the target to ``goal``, or None."""
    local = start.relative(goal)
    try:
        tvx, tvy, _ = target.inverse_twist(local.x, local.y, local.theta)
    except ValueError:
        return None
    vx, vy = rotate((tvx, tvy), start.theta)
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        return None
    n = np.array([vx, vy]) / speed                       # the contact normal, cue into target
    ghost = np.array([start.x, start.y]) - (cue.radius + target.radius) * n
    d = ghost - np.array([cue_start.x, cue_start.y])
    length = float(np.hypot(*d))
    # A cue already touching the target where it must hit it is struck along the normal.
    u = n if length == 0.0 else d / length
    cut = float(u @ n)
    if cut < math.cos(MAX_CUT):
        return None
    # Along the normal the target takes (1 + e) m_c / (m_c + m_t) of the cue's speed there.
    share = (1.0 + restitution) * cue.mass / (cue.mass + target.mass)
    contact_speed = speed / (share * cut)
    v0 = math.sqrt(contact_speed ** 2 + 2.0 * cue.friction * cue.gravity * length)
    return np.array([v0 * u[0], v0 * u[1], 0.0])


# -- from a solved twist to a shot ---------------------------------------------------------------
def _shot(mode, scene, struck, target, xi, goal, striker, planned):
    """Return the :class:`Shot` of world twist ``xi``, or raise InfeasibleStrike."""
    body, start = scene.bodies[struck], scene.poses[struck]
    twist = rotate(xi[:2], -start.theta) + (float(xi[2]),)
    strike = body.strike_for_twist(striker, start, twist)
    # What the strike found gives, played again: the prediction is of the strike struck.
    out = scene.simulate({struck: _world_twist(body, striker, start, strike)})
    played = _played(out)
    if not planned(played):
        raise ShotRefused('the strike found plays other contacts')
    moved = {n: p for n, p in out.poses.items() if p != scene.poses[n]}
    rest = out.poses[struck]
    v0 = math.hypot(xi[0], xi[1])
    plan = StrikePlan(start, rest, rest.theta - start.theta, 0, v0, float(xi[2]),
                      math.atan2(xi[1], xi[0]), strike, body.energy(*twist), out.duration,
                      tuple(names for _, names in played))
    contacts = tuple(names[1] if names[0] == struck else names[0] for _, names in played)
    return Shot(mode, struck, target, plan, contacts, moved, goal, plan.energy)


def _world_twist(body, striker, start, strike, speed_factor=1.0, delta=0.0):
    """Return the world twist a strike gives (optionally its speed scaled, turned by δ)."""
    vx, vy = rotate(strike.velocity, delta)
    out = body.strike(striker, start, strike.contact, strike.heading,
                      (speed_factor * vx, speed_factor * vy))
    wx, wy = rotate(out.twist[:2], start.theta)
    return wx, wy, out.twist[2]


def _branches(start, goal):
    """Return the rotations to try: the nearest turn first, then one more each way."""
    base = wrap_angle(goal.theta - start.theta)
    return [base + 2.0 * math.pi * k for k in TURNS]


def _best(candidates):
    """Return the least-energy shot of ``candidates`` [(shot | exception)], or raise."""
    shots = [c for c in candidates if isinstance(c, Shot)]
    if shots:
        return min(shots, key=lambda s: s.energy)
    reasons = sorted({str(c) for c in candidates}) or ['no contact order can be played']
    raise ShotRefused('; '.join(reasons[:4]))


# -- planning ------------------------------------------------------------------------------------
def bank_shot(obj, striker, start: Pose2D, goal: Pose2D, world: World, cushions, *,
              angle_tolerance, name='object'):
    """
    Return the least-energy :class:`Shot` off ``cushions`` (names, in order) to ``goal``.

    Solved on ``world``'s table with the object alone (the neighbours are checked after,
    :func:`play_shot`); the rotation branches of :data:`TURNS` are tried, the nearest
    first.  Raises :class:`ShotRefused` when none lands within 1e-6 m and
    ``angle_tolerance`` [rad] of the goal or none can be struck.
    """
    angle_tolerance = check.nonnegative('angle_tolerance', angle_tolerance, 'rad')
    if world.table is None:
        raise ShotRefused('a bank shot needs a table with cushions')
    walls = {w.name: w for w in world.table.walls}
    if not cushions or any(c not in walls for c in cushions):
        raise ValueError(f'cushions must name one or more of {sorted(walls)}; got {cushions!r}')
    order = [walls[c] for c in cushions]
    corners = _unfolded_path(start, goal, order, [_inset(obj, w, goal) for w in order],
                             world.table)
    if corners is None:
        raise ShotRefused(f'no path off {"/".join(cushions)} reaches the goal')
    if _path_blocked(corners, obj, world):
        raise ShotRefused(f'a neighbour stands on the path off {"/".join(cushions)}')
    scene = _scene(world, {name: (obj, start)})
    rho = math.sqrt(obj.inertia / obj.mass)
    tried = []
    for rotation in _branches(start, goal):
        seed = _bank_seed(obj, start, goal, order, world.table, rotation)
        if seed is not None:
            seed = _strikeable_seed(obj, striker, seed)
        played = None if seed is None else _bank_contacts(scene, name, seed, cushions,
                                                          striker)
        if played is None:
            tried.append(ShotRefused(f'no path off {"/".join(cushions)} reaches the goal'))
            break
        planned = _Planned(played)
        forward = _forward(scene, name, name, planned, striker)
        tried.append(_solved('bank', scene, name, name, forward, seed,
                             (goal.x, goal.y, start.theta + rotation), goal, striker, planned,
                             rho, angle_tolerance))
        if isinstance(tried[-1], Shot) or not tried[-1].turning:
            break                   # another turn helps only the striker's cone or the angle
    return _best(tried)


def carom(cue, cue_start: Pose2D, obj, start: Pose2D, goal: Pose2D, striker, world: World, *,
          angle_tolerance, cue_name='cue', name='object'):
    """
    Return the :class:`Shot` striking ``cue`` into ``obj`` (at ``start``) to send it to ``goal``.

    Solved on ``world``'s table with the two bodies alone (the neighbours are checked after,
    :func:`play_shot`).  Raises :class:`ShotRefused` when the cue cannot send the object
    within 1e-6 m and ``angle_tolerance`` [rad] of the goal (a carom turns its target only
    through the contact's friction), or the cue cannot be struck so.
    """
    angle_tolerance = check.nonnegative('angle_tolerance', angle_tolerance, 'rad')
    scene = _scene(world, {cue_name: (cue, cue_start), name: (obj, start)})
    planned = _Planned((('object', (cue_name, name)),), cue=cue_name)
    forward = _forward(scene, cue_name, name, planned, striker)
    seed = _carom_seed(cue, cue_start, obj, start, goal, world.restitution)
    if seed is not None:
        seed = _strikeable_seed(cue, striker, seed)
    if seed is None and start.distance_to(goal) == 0.0:
        raise ShotRefused('the goal is where the object already is: no carom moves it there')
    if seed is None:
        raise ShotRefused(f'{cue_name} cannot reach a contact that sends the object to the goal '
                          f'(cut beyond {math.degrees(MAX_CUT):.0f}°)')
    rho = math.sqrt(obj.inertia / obj.mass)
    target = (goal.x, goal.y, start.theta + wrap_angle(goal.theta - start.theta))
    return _best([_solved('carom', scene, cue_name, name, forward, seed, target, goal, striker,
                          planned, rho, angle_tolerance)])


def _solved(mode, scene, struck, target, forward, seed, goal_xyt, goal, striker, planned, rho,
            angle_tolerance):
    """
    Return the :class:`Shot` the Newton solve from ``seed`` finds, or the reason it fails.

    With an ``angle_tolerance`` of π or more the orientation is free: position alone is
    solved.
    """
    sol = solve_twist(forward, seed, goal_xyt, rho, spin_limit(scene.bodies[struck], striker),
                      rotation=angle_tolerance < math.pi)
    if sol is None:
        return ShotRefused(f'the {mode} plays other contacts than {planned}')
    xi, r = sol
    turned = abs(wrap_angle(r[2]))
    if math.hypot(r[0], r[1]) > 1e-6:
        return ShotRefused(f'the {mode} lands {math.hypot(r[0], r[1]):.3g} m from the goal')
    if turned > angle_tolerance:
        return ShotRefused(f'the {mode} turns the object at best to {turned:.3g} rad of the '
                           f'goal orientation (tolerance {angle_tolerance:g} rad)', True)
    try:
        shot = _shot(mode, scene, struck, target, xi, goal, striker, planned)
    except InfeasibleStrike as exc:
        return ShotRefused(f'the {mode} cannot be struck: {exc}', True)
    except ShotRefused as exc:
        return exc
    if shot.residual[0] > 1e-6 or shot.residual[1] > angle_tolerance:
        return ShotRefused(f'the {mode} struck lands {shot.residual[0]:.3g} m from the goal')
    return shot


# -- the shot in the whole world: clearance and error bounds -------------------------------------
def _swept(outcome, name, samples=120):
    """Return (n × 3) world poses of ``name`` over its slides (times dense near the start)."""
    end = max((t0 + (m.duration if m is not None else 0.0)
               for t0, _, m in outcome.tracks[name]), default=0.0)
    ts = end * (1.0 - np.linspace(1.0, 0.0, samples) ** 2)
    ts = np.union1d(ts, [t0 for t0, _, _ in outcome.tracks[name]])
    return np.array([tuple(outcome.pose_at(name, t)) for t in ts])


def play_shot(shot: Shot, striker, model, world: World, bodies):
    """
    Play ``shot`` in the whole world under the corners of ``model``'s box; return its verdict.

    ``bodies`` {name: (body, pose)} holds the shot's bodies (struck and target) where they
    start; ``world.neighbours`` the rest, which must stay untouched.  Returns
    (:class:`~.clearance.Verdict`, :class:`~..errors.ErrorBounds` of the target's rest): the
    strike's approach is held to :func:`~.clearance.check_approach`; under every corner
    every moving body must keep ``margin`` from the neighbours (:func:`_corner_verdict`),
    and a cue come to rest clear of the target's goal.  The corners of
    ``world.contact_errors`` for the contacts the shot plays are played too (the nominal
    strike where a cushion's or the objects' e and μ may lie).
    """
    others = {n: v for n, v in (world.neighbours or {}).items() if n not in bodies}
    approach = check_approach(_world_with(world, {**others, **{
        n: v for n, v in bodies.items() if n != shot.struck}}), shot.plan)
    if not approach.clear:
        return approach, None
    rests, least = [], approach.clearance
    corners = [(world, c) for c in _corners(model)]
    corners += [(w, (1.0, 1.0, 0.0)) for w in _contact_corners(shot, world)]
    for where, (factor, speed, delta) in corners:
        def surface(items):
            return {n: (b.with_friction(b.friction * factor), p) if factor != 1.0 else (b, p)
                    for n, (b, p) in items.items()}
        try:
            scene = _scene(where, surface(bodies), surface(others))
        except ShotRefused as exc:
            return _refusal(str(exc), ''), None
        body, start = scene.bodies[shot.struck], scene.poses[shot.struck]
        try:
            xi = _world_twist(body, striker, start, shot.plan.strike, speed, delta)
        except ValueError:
            continue
        out = scene.simulate({shot.struck: xi})
        verdict = _corner_verdict(shot, scene, out, bodies, _world_with(world, others))
        if not verdict.clear:
            return verdict, None
        least = min(least, verdict.clearance)
        rests.append(out.poses[shot.target])
    return _clear_rest(shot, world, bodies, rests, least)


def _contact_corners(shot, world):
    """
    Return the worlds at the corners of ``world.contact_errors`` the shot's contacts play.

    For the cushions when the shot meets one, for the objects when it strikes one with
    another: (e ± Δe) × (μ ± Δμ), e held to [0, 1] and μ ≥ 0.
    """
    walls = {w.name for w in world.table.walls} if world.table is not None else set()
    (de_c, dmu_c), (de_o, dmu_o) = world.contact_errors
    cushion = (world.table.restitution, world.table.friction) if walls else (0.0, 0.0)
    objects = (world.restitution, world.friction)
    out = []
    for kind, (e, mu), (de, dmu) in (('cushion', cushion, (de_c, dmu_c)),
                                     ('object', objects, (de_o, dmu_o))):
        played = any((c in walls) == (kind == 'cushion') for c in shot.contacts)
        if not played or de == dmu == 0.0:
            continue
        for se, smu in itertools.product((-1.0, 1.0), repeat=2):
            pair = (min(max(e + se * de, 0.0), 1.0), max(mu + smu * dmu, 0.0))
            out.append(world.with_contacts(pair, objects, world.contact_errors)
                       if kind == 'cushion' else
                       world.with_contacts(cushion, pair, world.contact_errors))
    return out


def play_strike(world: World, bodies, struck, striker, strike, speed_factor=1.0, delta=0.0):
    """
    Return the :class:`~.scene.SceneOutcome` of ``strike`` on ``struck`` among ``bodies``.

    The scene holds ``world``'s table and contact parameters and ``bodies`` {name: (body,
    pose)} only, in their order (a carom's cue first, as :func:`carom` names them);
    ``strike`` (a :class:`~..striker.Strike`) is played through the struck body's impact
    (:meth:`~..body.Body.strike`), its velocity scaled by ``speed_factor`` and turned by
    ``delta`` [rad].  The forward model of a shot played again.  Raises
    :class:`ShotRefused` when the bodies cannot be placed so, ValueError when the contact
    lies off the struck body.
    """
    scene = _scene(world, bodies)
    body, start = scene.bodies[struck], scene.poses[struck]
    return scene.simulate({struck: _world_twist(body, striker, start, strike, speed_factor,
                                                delta)})


def _corner_verdict(shot, scene, out, bodies, rest_of_world):
    """
    Return whether one corner's play keeps clear of every body but the shot's own.

    A corner may play other contacts than the plan (the cue stops short, the target meets a
    cushion): that is an error of the shot, bounded by :func:`shot_bounds`, and the goal is
    planned again from where things rest; but it may not touch, nor pass within the margin
    of, a body the shot does not strike.
    """
    touched = sorted({n for e in out.events for n in e.names} & set(rest_of_world.neighbours))
    if touched:
        return _refusal(f'the {shot.mode} meets {touched[0]} under the errors', touched[0])
    least = math.inf
    for n in bodies:
        if out.poses[n] != scene.poses[n]:
            g, near = path_clearance(scene.bodies[n], _swept(out, n), rest_of_world)
            least = min(least, g)
            if g < rest_of_world.margin:
                return _refusal(f'the {shot.mode} passes within {g:.3g} m of {near}', near)
    return _verdict_clear(least)


def _clear_rest(shot, world, bodies, rests, least):
    """Return the verdict and bounds once the corners are played: a cue must rest clear."""
    if shot.struck != shot.target:
        why = _cue_rest_problem(shot, world, bodies)
        if why:
            return _refusal(why, shot.struck), None
    return _verdict_clear(least), shot_bounds(shot, bodies[shot.target][1], rests)


def _cue_rest_problem(shot, world, bodies):
    """
    Return why a carom's cue may not come to rest where it does, or ''.

    Clear of the target's goal and of every goal asked for another object
    (``world.goals``); a cue with a goal of its own rests where the striker reaches it, so
    that its goal can still be reached (a cue left out of reach would end it).
    """
    name = shot.struck
    cue, _ = bodies[name]
    rest = shot.rests[name]
    asked = {shot.target: (bodies[shot.target][0], shot.goal)}
    for other, pose in (world.goals or {}).items():
        if other != name and other in (world.neighbours or {}):
            asked[other] = (world.neighbours[other][0], pose)
    g, near = path_clearance(cue, [tuple(rest)], World(None, asked))
    if g < world.margin:
        whose = 'the goal' if near == shot.target else f"{near}'s goal"
        return f'the cue comes to rest {g:.3g} m from {whose}'
    if name in (world.goals or {}) and not _within_reach(world, cue, rest):
        return f'{name} would come to rest out of reach, where its own goal cannot be struck for'
    return ''


def shot_bounds(shot: Shot, start: Pose2D, rests):
    """
    Return the sampled :class:`~..errors.ErrorBounds` of the target's rest about the plan's.

    ``rests`` the target's rest poses under the corners of the error box (the nominal
    among them); ``start`` the target's start pose.  Not a proof (``proved`` False).
    """
    p = shot.rests.get(shot.target, start)
    xy = np.array([[r.x, r.y] for r in rests]) - [p.x, p.y]
    h = math.atan2(p.y - start.y, p.x - start.x)
    along = xy @ [math.cos(h), math.sin(h)]
    across = xy @ [-math.sin(h), math.cos(h)]
    dist = [math.hypot(r.x - start.x, r.y - start.y) for r in rests]
    rot = [r.theta - start.theta for r in rests]
    return ErrorBounds(float(np.max(np.hypot(xy[:, 0], xy[:, 1]))),
                       max(abs(wrap_angle(r.theta - p.theta)) for r in rests),
                       (min(dist), max(dist)), (min(rot), max(rot)), proved=False,
                       along=(float(along.min()), float(along.max())),
                       across=(float(across.min()), float(across.max())))


def _corners(model):
    """Return (friction factor, speed factor, direction [rad]): the nominal, then the box's."""
    box = model.box()
    out = [(1.0, 1.0, 0.0)]
    for fs, ss, ds in itertools.product((-1, 1), repeat=3):
        c = (1.0 + fs * box.friction_spread, 1.0 + ss * box.speed_error, ds * box.direction_error)
        if c not in out:
            out.append(c)
    return out


def _world_with(world, neighbours):
    return replace(world, neighbours=neighbours)


def _refusal(reason, blocker):
    return Verdict(False, reason, blocker)


def _verdict_clear(least):
    return Verdict(True, clearance=least)


def plan_bank_shots(obj, striker, start: Pose2D, goal: Pose2D, model, world: World, *,
                    angle_tolerance, name='object', cushions=(1, 2)):
    """
    Return (shot, bounds) of the least-energy bank shot that keeps clear of ``world``.

    Off as many cushions as ``cushions`` says, one then (only when none of one does) two;
    each checked by :func:`play_shot` under ``model``.  Raises :class:`ShotRefused` with
    the reasons when none is clear.
    """
    _check_name(name, world)
    if world.table is None:
        raise ShotRefused('a bank shot needs a table with cushions')
    if not _within_reach(world, obj, start):
        raise ShotRefused('no clear bank shot: the object lies out of reach')
    reasons = []
    for count in cushions:
        found = []
        for order in [o for o in cushion_orders(world.table, count) if len(o) == count]:
            got = _checked(lambda o=order: bank_shot(obj, striker, start, goal, world, o,
                                                     angle_tolerance=angle_tolerance,
                                                     name=name),
                           f'off {"/".join(order)}', striker, model, world, {name: (obj, start)})
            (found if isinstance(got, tuple) else reasons).append(got)
        if found:
            return min(found, key=lambda sb: sb[0].energy)
    raise ShotRefused('no clear bank shot: ' + _summary(reasons))


def plan_caroms(obj, striker, start: Pose2D, goal: Pose2D, model, world: World, *,
                angle_tolerance, name='object'):
    """
    Return (shot, bounds) of the least-energy carom with a neighbour as the cue.

    Every neighbour of ``world`` is tried as the cue (but those ``world.placed`` at their
    goals, and those out of reach); the shot is checked by
    :func:`play_shot` with the other neighbours.  Raises :class:`ShotRefused` when none is
    clear.
    """
    _check_name(name, world)
    found, reasons = [], []
    for cue_name, (cue, cue_pose) in (world.neighbours or {}).items():
        if cue_name in world.placed:
            reasons.append(f'{cue_name} is at its goal')
            continue
        if not _within_reach(world, cue, cue_pose):
            reasons.append(f'{cue_name} lies out of reach')
            continue
        got = _checked(lambda c=cue, p=cue_pose, n=cue_name: carom(
            c, p, obj, start, goal, striker, world, angle_tolerance=angle_tolerance,
            cue_name=n, name=name), f'with {cue_name}', striker, model, world,
            {cue_name: (cue, cue_pose), name: (obj, start)})
        (found if isinstance(got, tuple) else reasons).append(got)
    if found:
        return min(found, key=lambda sb: sb[0].energy)
    raise ShotRefused('no clear carom: ' + _summary(reasons or ['no neighbour to strike with']))


def _check_name(name, world):
    """Refuse an object named as one of its neighbours (the scene would hold one of the two)."""
    if name in (world.neighbours or {}):
        raise ValueError(f'the object is named {name!r}, as one of its neighbours is')


def _checked(solve, label, striker, model, world, bodies):
    """Return (shot, bounds) of ``solve()``'s shot if :func:`play_shot` clears it, else why not."""
    try:
        shot = solve()
    except ShotRefused as exc:
        return f'{label}: {exc}'
    verdict, bounds = play_shot(shot, striker, model, world, bodies)
    return (shot, bounds) if verdict.clear else f'{label}: {verdict.reason}'


def _within_reach(world, body, pose):
    """Whether any point of the body's outline at ``pose`` lies within the striker's reach."""
    if world.reach is None:
        return True
    return any(inside_polygon(world.reach, *pose.apply(p)) for p in body.outline(32))


def _summary(reasons, most=3):
    """Return the first ``most`` reasons joined, and how many more there were."""
    more = len(reasons) - most
    return '; '.join(reasons[:most]) + (f'; and {more} more' if more > 0 else '')


def unplanned(events, planned):
    """
    Return how many of a scene's ``events`` (:class:`~.scene.Contact`) no plan asked for.

    ``planned`` the plan's contacts (:attr:`StrikePlan.contacts`), pairs of names in order;
    a planned pair met several times running (a polygon's corners on a cushion) counts once.
    """
    left, last, count = list(planned), None, 0
    for event in events:
        pair = set(event.names)
        if left and pair == set(left[0]):
            last = left.pop(0)
        elif last is None or pair != set(last):
            count += 1
            last = None                  # a planned pair met again after this is not a run
    return count
