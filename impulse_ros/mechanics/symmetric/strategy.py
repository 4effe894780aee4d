"""
Planning strikes between planar poses: angle branches and multi-strike strategies (§5.4).

Poses are (x [m], y [m], θ [rad]) in a fixed world frame (REP-105 ``odom``).
A rotationally symmetric object slides in a straight line along its initial
velocity, so one strike from ``start`` to ``goal`` is the inverse sliding
problem for ``d = |goal − start|`` and a rotation α ≡ θ_goal − θ_start (mod 2π),
followed by the impact problem for heading ``atan2(goal − start)``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

from .impact import cone_limit, impact, strike_for
from .. import validate as check
from ..body import require_body
from ..geometry import Pose2D, pose_after_slide, TWO_PI, wrap_angle
from ..striker import Infeasibility, InfeasibleStrike, Strike, Striker

__all__ = ['StrikePlan', 'plan_strike', 'plan_strikes', 'rest_pose', 'execute_strikes']


@dataclass(frozen=True)
class StrikePlan:
    """One planned strike and what it is predicted to do."""

    start: Pose2D
    goal: Pose2D  #: the rest pose this strike aims at
    rotation: float  #: α [rad]: the branch θ_goal − θ_start + 2πk chosen
    branch: int  #: k
    v0: float  #: [m/s] object speed after impact
    omega0: float  #: [rad/s]
    heading: float  #: [rad] direction of v0
    strike: Strike  #: contact point and striker velocity (world)
    energy: float  #: [J] kinetic energy given to the object
    duration: float  #: [s] predicted slide time
    #: the contacts the strike is planned to play, in order: pairs of names as a scene names
    #: them (a cushion by its side); empty for a free slide (a bank shot or a carom has some)
    contacts: tuple = ()

    @property
    def distance(self):
        return self.start.distance_to(self.goal)


def rest_pose(obj, start: Pose2D, heading, v0, omega0):
    """Rest pose after leaving ``start`` at v0 [m/s] along ``heading`` [rad], spinning at ω0."""
    check.instance('start', start, Pose2D)
    return pose_after_slide(start, heading, *obj.slide(v0, omega0))


def execute_strikes(obj, striker, start: Pose2D, plans):
    """Play ``plans`` through the forward impact and sliding models: [(impact, rest pose)]."""
    require_body(obj)
    check.instance('start', start, Pose2D)
    plans = list(plans)
    for p in plans:
        check.instance('plans item', p, StrikePlan)
    out, pose = [], start
    for p in plans:
        hit = impact(obj, striker, (pose.x, pose.y), p.strike.contact, p.strike.velocity)
        pose = rest_pose(obj, pose, hit.heading, hit.speed, hit.omega)
        out.append((hit, pose))
    return out


def _candidates(delta, max_turns):
    base = wrap_angle(delta)
    ks = sorted(range(-max_turns, max_turns + 1), key=lambda k: abs(base + TWO_PI * k))
    return [(k, base + TWO_PI * k) for k in ks]


def _check_plan_args(obj, striker, start, goal):
    require_body(obj)
    check.instance('striker', striker, Striker)
    check.instance('start', start, Pose2D)
    check.instance('goal', goal, Pose2D)


def plan_strike(
    obj,
    striker: Striker,
    start: Pose2D,
    goal: Pose2D,
    max_turns=2,
    rotation=None,
    check_speed=True,
):
    """
    Least-energy feasible single strike from ``start`` to rest at ``goal``.

    Tries the rotations α = wrap(θ_goal − θ_start) + 2πk, |k| ≤ max_turns (0–8;
    both directions of spin) unless ``rotation`` [rad] fixes α.  Raises
    :class:`InfeasibleStrike` (with every branch's reason) when none is inside
    the friction cone and (``check_speed``) the speed limit.  Branches whose
    |α| R / d lies beyond the cone are refused before the inverse is solved.
    """
    _check_plan_args(obj, striker, start, goal)
    max_turns = check.count('max_turns', max_turns, low=0, high=8)
    if rotation is not None:
        rotation = check.real('rotation', rotation, 'rad')
    check_speed = check.flag('check_speed', check_speed)
    d = start.distance_to(goal)
    if not math.isfinite(d):
        raise InfeasibleStrike(f'the goal is too far away to plan for (distance {d} m)',
                               Infeasibility.TOO_FAR)
    heading = start.heading_to(goal)
    options = (
        [(0, float(rotation))]
        if rotation is not None
        else _candidates(goal.theta - start.theta, max_turns)
    )
    best, reasons, causes = None, [], set()
    q_max = ratio_limit(obj, striker)
    for k, alpha in options:
        if d == 0.0 and alpha == 0.0:
            raise InfeasibleStrike('start and goal coincide: nothing to strike',
                                   Infeasibility.COINCIDE)
        if d > 0.0 and abs(alpha) * obj.radius > q_max * d * (1.0 + 1e-6):
            reasons.append(
                f'α={alpha:+.3f} rad: |α| R / d = {abs(alpha) * obj.radius / d:.4g} is beyond '
                f'the friction cone ({q_max:.4g})'
            )
            causes.add(Infeasibility.OUTSIDE_CONE)
            continue
        v0, omega0 = obj.solve_inverse(d, alpha)
        try:
            strike = strike_for(
                obj, striker, (start.x, start.y), heading, v0, omega0, check_speed=check_speed
            )
        except InfeasibleStrike as exc:
            reasons.append(f'α={alpha:+.3f} rad: {exc}')
            causes |= exc.causes
            continue
        energy = obj.energy(v0, 0.0, omega0)
        if best is None or energy < best.energy:
            duration = obj.slide_full(v0, omega0).duration
            best = StrikePlan(start, goal, alpha, k, v0, omega0, heading, strike, energy, duration)
    if best is None:
        raise InfeasibleStrike('no single strike reaches the goal: ' + '; '.join(reasons),
                               Infeasibility.NO_SINGLE, causes)
    return best


def ratio_limit(obj, striker):
    """Largest |α| R / d one strike can produce (cone edge mapped through Θ/X)."""
    beta = math.atan(cone_limit(obj, striker))
    x, th, _ = obj.table.scalar(beta)
    return th / x


def _legs(obj, striker, start, goal, margin):
    """Waypoints for the two-strike plan: out to the bisector and back."""
    d = start.distance_to(goal)
    alpha = wrap_angle(goal.theta - start.theta)
    q = ratio_limit(obj, striker)
    if q <= 0.0:
        raise InfeasibleStrike(
            'the striker has no friction (μ_s = 0): it cannot turn the object at all',
            Infeasibility.NO_FRICTION)
    reach = max(0.5 * d, margin * abs(alpha) * obj.radius / (2.0 * q))
    mx, my = 0.5 * (start.x + goal.x), 0.5 * (start.y + goal.y)
    off = math.sqrt(max(reach * reach - 0.25 * d * d, 0.0))
    ux, uy = ((goal.x - start.x) / d, (goal.y - start.y) / d) if d > 0 else (1.0, 0.0)
    mid = Pose2D(mx - uy * off, my + ux * off, start.theta + 0.5 * alpha)
    return [(start, mid, 0.5 * alpha), (mid, goal, 0.5 * alpha)]


def _subdivide(legs, parts):
    out = []
    for a, b, alpha in legs:
        for i in range(parts):
            f0, f1 = i / parts, (i + 1) / parts
            out.append((a.toward(b, f0, alpha), a.toward(b, f1, alpha), alpha / parts))
    return out


def plan_strikes(
    obj,
    striker: Striker,
    start: Pose2D,
    goal: Pose2D,
    max_strikes=8,
    final_distance=None,
    margin=1.02,
):
    """
    Plan a sequence of strikes from ``start`` to ``goal`` (error-free model).

    One strike when one suffices.  Otherwise, without errors, two always do
    when the speed limit allows (§5.4): out to a point on the bisector far
    enough that each leg, turning α/2, lies inside the friction cone, then in.
    Legs beyond the speed limit are split evenly (same α/d, so same cone).
    ``final_distance`` [m] > 0 asks for a last approach strike no longer than
    that (errors scale with the energy transferred, §5.3); ``margin`` ≥ 1 keeps
    the legs of the two-strike plan that far inside the cone (ratio q/margin).
    Raises :class:`InfeasibleStrike` when more than ``max_strikes`` (≥ 1) would
    be needed.
    """
    _check_plan_args(obj, striker, start, goal)
    max_strikes = check.count('max_strikes', max_strikes, low=1)
    if final_distance is not None:
        final_distance = check.positive('final_distance', final_distance, 'm')
    margin = check.real('margin', margin, '', 1.0, 100.0)
    if start.distance_to(goal) == 0.0 and start.angle_error(goal) == 0.0:
        return []
    if final_distance is not None and start.distance_to(goal) > final_distance:
        # Approach point on the straight line, at final_distance before the goal.
        d = start.distance_to(goal)
        f = 1.0 - final_distance / d
        waypoint = start.toward(goal, f)
        if max_strikes < 2:
            raise InfeasibleStrike('an approach strike needs max_strikes ≥ 2',
                                   Infeasibility.TOO_MANY)
        head = plan_strikes(obj, striker, start, waypoint, max_strikes - 1, None, margin)
        if len(head) >= max_strikes:
            raise InfeasibleStrike(f'goal not reachable within {max_strikes} strikes',
                                   Infeasibility.TOO_MANY)
        tail = plan_strikes(obj, striker, waypoint, goal, max_strikes - len(head), None, margin)
        return head + tail
    try:
        return [plan_strike(obj, striker, start, goal)]
    except InfeasibleStrike as single_failure:
        first_reason = str(single_failure)
    d, alpha = start.distance_to(goal), wrap_angle(goal.theta - start.theta)
    if d > 0.0 and abs(alpha) * obj.radius <= ratio_limit(obj, striker) * d / margin:
        legs = [(start, goal, alpha)]  # inside the cone: only the speed limit binds
    else:
        legs = _legs(obj, striker, start, goal, margin)
    for parts in range(1, max_strikes + 1):
        pieces = _subdivide(legs, parts)
        if len(pieces) > max_strikes:
            break
        try:
            plans = [plan_strike(obj, striker, p0, p1, rotation=turn) for p0, p1, turn in pieces]
        except InfeasibleStrike:
            continue
        # Report the goal pose exactly as asked (θ as given, not unwrapped).
        plans[-1] = replace(plans[-1], goal=goal)
        return plans
    raise InfeasibleStrike(f'goal not reachable within {max_strikes} strikes ({first_reason})',
                           Infeasibility.TOO_MANY)
