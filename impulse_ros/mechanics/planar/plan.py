"""
Strike planning for non-symmetric planar objects: single strikes and chains (paper §5.1, §5.4).

Frames and units: SI, radians; poses are world-frame :class:`Pose2D`, twists are in the body
frame of the pose they are played at.  One strike when the inverse slide
(:meth:`PlanarObject.solve_inverse`) and the inverse impact (:func:`.impact.strike_for_twist`)
both succeed; otherwise chains of strikes seeded from the object's strike table and refined by
Gauss–Newton (:mod:`.chain`).  Nothing is remembered between calls but the strike tables
(functions of the object and the striker friction alone).
"""
from __future__ import annotations

from dataclasses import dataclass
import math

from .chain import leg_twist, solve_legs, SPEEDS, strike_table
from .impact import strike_for_twist
from .inverse import solve_inverse
from .. import validate as check
from ..body import Body, kinetic_energy
from ..geometry import Pose2D, rotate, TWO_PI, wrap
from ..striker import Infeasibility, InfeasibleStrike, Strike, Striker

__all__ = ['PlanarStrikePlan', 'plan_planar_strike', 'plan_planar_strikes', 'SMALL_GOAL',
           'SEEDS', 'SEED_MARGIN', 'REFINE', 'NEAR_FRACTION', 'NEAR_ITER', 'NEAR_DROP',
           'PROBE']


@dataclass(frozen=True)
class PlanarStrikePlan:
    """One planned strike on a non-symmetric object and its predicted outcome (world frame)."""

    start: object            #: Pose2D before the strike
    strike: Strike           #: contact, inward-normal heading, striker velocity (world)
    velocity: tuple          #: (vx, vy) [m/s] of the centre of mass after impact, world frame
    omega: float             #: [rad/s]
    predicted: object        #: Pose2D rest pose predicted by the forward slide
    twist: tuple             #: (vx, vy, ω) in the body frame of ``start``
    energy: float            #: [J] kinetic energy given to the object
    duration: float = math.nan   #: [s] predicted time from the strike to rest
    distance: float = math.nan   #: [m] straight-line travel of the centre of mass


def _relative_goal(start, goal):
    """(x [m], y [m], θ [rad]) of ``goal`` in the body frame of ``start`` (θ unwrapped)."""
    dx, dy = goal.x - start.x, goal.y - start.y
    c, s = math.cos(start.theta), math.sin(start.theta)
    return c * dx + s * dy, -s * dx + c * dy, goal.theta - start.theta


def _plan_from_twist(obj, striker, start, tw):
    """Plan of the body twist ``tw`` played at ``start``: its strike and predicted rest."""
    strike = strike_for_twist(obj, striker, start, *tw)
    rest = obj.slide_full(*tw)
    pred = start.compose(Pose2D(rest.x, rest.y, rest.theta))
    energy = kinetic_energy(obj.mass, obj.inertia, *tw)
    return PlanarStrikePlan(start, strike, rotate(tw[:2], start.theta), tw[2], pred,
                            tuple(float(v) for v in tw), energy, rest.duration,
                            math.hypot(rest.x, rest.y))


#: Relative size [of λ] of the twist perturbations by which :class:`_Strikable` probes.
PROBE = 1e-4


class _Strikable:
    """
    Whether a body twist at ``start`` can be given by a strike, or one near it can.

    The inverse slide's ``admissible`` (:func:`.inverse.newton`): it judges the loose root,
    and refuses it when the twist and its six neighbours ±PROBE λ along (vx, vy, ρω) all
    have no strike (λ = |(vx, vy, ρω)|), so that no twist within PROBE λ/√3 of it has one
    where the edge of the strikable twists is flat on that scale; polishing moves the root
    ~1e-7 λ.  Asked ``within`` a wider radius (a fraction of λ: a root judged early, before
    the loose stage), its neighbours lie that far.  ``reasons`` keeps why each refused twist
    had no strike.
    """

    def __init__(self, obj, striker, start):
        self.obj, self.striker, self.start = obj, striker, start
        self.reasons = []

    def __call__(self, tw, within=None):
        """Return True when ``tw`` (vx, vy [m/s], ω [rad/s]) or a neighbour has a strike."""
        rho = self.obj.rho
        h = (PROBE if within is None else within) * \
            math.sqrt(tw[0] ** 2 + tw[1] ** 2 + (rho * tw[2]) ** 2)
        probes = [tw]
        for k, step in ((0, h), (1, h), (2, h / rho)):
            for sign in (1.0, -1.0):
                p = list(tw)
                p[k] += sign * step
                probes.append(p)
        why = None
        for p in probes:
            try:
                strike_for_twist(self.obj, self.striker, self.start, *p)
                return True
            except InfeasibleStrike as exc:
                why = why or str(exc)
        self.reasons.append(why)
        return False


def _single(obj, striker, start_pose, goal_pose):
    """(single-strike plans, reasons of failure) over the rotation branches (see below)."""
    check.instance('start', start_pose, Pose2D)
    check.instance('goal', goal_pose, Pose2D)
    gx, gy, gth = _relative_goal(start_pose, goal_pose)
    base = wrap(gth)
    if gx == 0.0 and gy == 0.0 and base == 0.0:
        raise InfeasibleStrike('start and goal coincide: nothing to strike',
                               Infeasibility.COINCIDE)
    strikable = _Strikable(obj, striker, start_pose)
    reasons, plans = [], []
    tries = [(base, True)]
    if base != 0.0:
        tries.append((base - math.copysign(TWO_PI, base), False))
    for alpha, branches in tries:
        try:
            tw = solve_inverse(obj, gx, gy, alpha, branches, strikable)
            plans.append(_plan_from_twist(obj, striker, start_pose, tw))
            break
        except InfeasibleStrike as exc:
            # Admitted by a strikable neighbour, not itself: the other turn may be.
            reasons.append(str(exc))
        except ValueError as exc:
            reasons += strikable.reasons or [str(exc)]
            break               # every turn solved was refused, or none converged
    return plans, list(dict.fromkeys(reasons))     # each reason once (both turns may give it)


def plan_planar_strike(obj: Body, striker: Striker, start_pose, goal_pose):
    """
    Least-energy single strike sliding the object from ``start_pose`` to rest at ``goal_pose``.

    Poses are world-frame :class:`Pose2D` (x, y [m], θ [rad]); the rotation is taken modulo 2π
    and both the least-energy branch and the opposite turn are tried.  Raises InfeasibleStrike
    (with the reasons) when neither can be produced by one strike.
    """
    plans, reasons = _single(obj, striker, start_pose, goal_pose)
    if not plans:
        raise InfeasibleStrike('no single strike reaches the goal: ' + '; '.join(reasons),
                               Infeasibility.NO_SINGLE)
    return min(plans, key=lambda p: p.energy)


#: Goals smaller than this many of the table's shortest slides get scaled seeds first.
SMALL_GOAL = 2.0
#: Table seeds considered per chain length, refined in order of their own energy.
SEEDS = 16
#: A seed whose own energy exceeds the best converged chain's by this factor is not refined
#: (a refined chain's energy stays within ~15 % of its seed's on the tables here).
SEED_MARGIN = 1.0
#: At most this many seeds are refined per chain length once one has converged.
REFINE = 2


def _blow_up(obj, rel):
    """Return the factor K ≥ 1.2 that brings a small relative goal to table size, or None."""
    th = wrap(rel[2])
    size = max(math.hypot(rel[0], rel[1]), obj.radius * abs(th))
    shortest = SPEEDS[0] ** 2 / (2.0 * obj.friction * obj.gravity)
    if size == 0.0 or size * 1.2 > SMALL_GOAL * shortest:
        return None
    return SMALL_GOAL * shortest / size


#: A last strike may miss the goal by this fraction of the tolerance when no exact one exists.
NEAR_FRACTION = 0.25
#: Gauss–Newton iterations allowed to a near single strike (it lands near or it does not).
NEAR_ITER = 4
#: ... and gives up as soon as a step keeps more than this fraction of the residual.
NEAR_DROP = 0.9


def _check_tolerance(tolerance):
    """Return the (position [m], angle [rad]) tolerance as floats, or None."""
    if tolerance is None:
        return None
    try:
        tol_pair = [check.real('tolerance', t) for t in tolerance]
    except TypeError:
        raise TypeError(f'tolerance must be (position [m], angle [rad]); got {tolerance!r}')
    if len(tol_pair) != 2 or min(tol_pair) <= 0.0:
        raise ValueError(f'tolerance must be two numbers > 0 (position [m], angle [rad]); '
                         f'got {tolerance!r}')
    return tol_pair


class _Search:
    """
    The seeds, refinements and checks of one :func:`plan_planar_strikes` call.

    Built per call and dropped with it: no state outlives the call.
    """

    def __init__(self, obj, striker, start, goal):
        self.obj, self.striker, self.start, self.goal = obj, striker, start, goal
        self.table = strike_table(obj, striker.friction)
        self.factor = self.table.speed_factor(obj)
        self.rel = _relative_goal(start, goal)
        self.blow = _blow_up(obj, self.rel)

    def build(self, tws):
        """Plans of the body twists played in turn from the start (raise if infeasible)."""
        plans, pose = [], self.start
        for tw in tws:
            plan = _plan_from_twist(self.obj, self.striker, pose, tw)
            plans.append(plan)
            pose = plan.predicted
        return plans

    def seeds(self, legs, count):
        """
        Seeds [(energy [J], features, parameters)], least energy first (ties: nearest first).

        The scaled seeds of a small goal (:func:`_blow_up`), then the table's own.
        """
        out = []
        if self.blow is not None:
            root = math.sqrt(self.blow)
            out = [(f, [[v[0], v[1], v[2] / root] for v in u])
                   for f, u in self.table.seeds(tuple(self.blow * g for g in self.rel), legs,
                                                self.striker, count // 2, self.factor)]
        out += self.table.seeds(self.rel, legs, self.striker, count, self.factor)
        feats = self.table.features
        rated = []
        for rank, (f, u) in enumerate(out):
            tws = [leg_twist(self.obj, feats[k], v, self.table.phi_max) for k, v in zip(f, u)]
            energy = sum(kinetic_energy(self.obj.mass, self.obj.inertia, *t) for t in tws)
            rated.append((energy, rank, f, u))
        return [(e, f, u) for e, _, f, u in sorted(rated)]

    def attempt(self, feats, seed, bound=math.inf, accept=None, within=None, max_iter=30,
                min_drop=None, reach=None):
        """Refine a seed; (plans, energy) when its chain ends within ``within`` of the goal."""
        got = solve_legs(self.obj, self.table, feats, seed, self.rel, bound=bound,
                         accept=accept, max_iter=max_iter, min_drop=min_drop, reach=reach)
        if got is None:
            return None
        try:
            plans = self.build(got[1])
        except (InfeasibleStrike, ValueError):
            return None         # over the speed limit, or the contact choice changed
        end, goal = plans[-1].predicted, self.goal
        if within is None:
            within = (1e-8 * max(1.0, self.start.distance_to(goal)), 1e-8)
        if math.hypot(end.x - goal.x, end.y - goal.y) > within[0] \
                or abs(wrap(end.theta - goal.theta)) > within[1]:
            return None
        return plans, sum(p.energy for p in plans)

    def near(self, tol_pair):
        """Find the least-energy single strike landing within NEAR_FRACTION of the tolerance."""
        tol_p, tol_a = (NEAR_FRACTION * t for t in tol_pair)
        weight = self.table.weight

        def close(r):
            return math.hypot(r[0], r[1]) <= tol_p and abs(r[2]) <= tol_a * weight
        # Within ``close`` only if |r| ≤ reach: a chain's first step can rule that out.
        best, reach = None, math.hypot(tol_p, tol_a * weight)
        for _, feats, seed in self.seeds(1, 1):
            got = self.attempt(feats, seed, math.inf if best is None else best[1], close,
                               (tol_p, tol_a), NEAR_ITER, NEAR_DROP, reach)
            if got is not None and (best is None or got[1] < best[1]):
                best = got
        return best

    def chains(self, max_strikes):
        """
        Least-energy exact chain of the fewest strikes (2 or 3) among the seeds refined.

        Seeds go cheapest first (their own energy); each is refined against the best chain so
        far (a dearer one is given up early); after the first converged chain at most REFINE
        more are refined, none dearer than SEED_MARGIN × the best.
        """
        for legs in range(2, min(max_strikes, 3) + 1):
            best, extra = None, 0
            for energy, feats, seed in self.seeds(legs, SEEDS):
                if best is not None:
                    if energy > SEED_MARGIN * best[1] or extra >= REFINE:
                        break
                    extra += 1
                got = self.attempt(feats, seed, math.inf if best is None else best[1])
                if got is not None and (best is None or got[1] < best[1]):
                    best = got
            if best is not None:
                return best[0]
        return None


def plan_planar_strikes(obj: Body, striker: Striker, start, goal, max_strikes=4,
                        tolerance=None):
    """
    Strikes from ``start`` to ``goal`` (world Pose2D), the fewest that reach it.

    One strike when :func:`plan_planar_strike` finds one (least energy, exact).  Otherwise
    chains of 2 or 3 (≤ ``max_strikes``) strikes that are feasible by construction (contact
    on an end disc or edge, impulse inside the striker's friction cone with a margin,
    approach not blocked, within ``striker.max_speed``): seeded from the object's table of
    strike rest poses and their pair compositions (for a goal much smaller than the table's
    slides, also from the chains of the goal blown up K-fold with speeds divided by √K:
    small slides are homogeneous of degree two in the twist) and refined by Gauss–Newton
    (:mod:`impulse_ros.mechanics.planar.chain`).  Every seed is refined (one dearer than the
    best chain so far is given up early) and the least total kinetic energy [J] among the
    converged chains with the fewest strikes wins.  The answer depends on the arguments
    alone, to the inverse slide's tolerance: all that carries over between calls is the
    object's remembered inverse slides (:class:`.inverse.RecentRoots`, a chain's strikes
    among them), which only choose where Newton starts.  Raises InfeasibleStrike, with the
    reason, when no chain within ``max_strikes`` reaches the goal.

    ``tolerance`` (position [m], angle [rad]) also accepts one strike that lands within
    ``NEAR_FRACTION`` of it when no strike reaches the goal exactly.  That ends a goal on a
    real table: a barbell's single strikes reach only a thin slab of poses, so after an
    imperfect strike the exact remaining strike may no longer exist, and exact re-planning
    would then go on prepending small correcting strikes.
    """
    max_strikes = check.count('max_strikes', max_strikes)
    tol_pair = _check_tolerance(tolerance)
    plans, reasons = _single(obj, striker, start, goal)
    if plans:
        return [min(plans, key=lambda p: p.energy)]
    first = 'no single strike reaches the goal: ' + '; '.join(reasons)
    search = _Search(obj, striker, start, goal)
    if tol_pair is not None:
        near = search.near(tol_pair)
        if near is not None:
            return near[0]
    plans = search.chains(max_strikes)
    if plans is None:
        raise InfeasibleStrike(f'goal not reachable within {max_strikes} strikes: no feasible '
                               f'chain of strikes converged (single strike: {first})',
                               Infeasibility.TOO_MANY)
    return plans
