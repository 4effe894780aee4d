"""
The inverse slide of a non-symmetric planar object: the least-energy twist reaching a pose.

Frames and units: SI, radians; the goal (x, y, θ) is in the body frame of the start pose and
the twist (vx, vy, ω) too.  ``obj`` is a :class:`PlanarObject` (``mass``, ``inertia``,
``rho``, ``mu_g``, ``mean_support_radius``, ``equivalent_disc()`` and the slide of
:mod:`.slide`).

Method.  A damped Newton/Broyden iteration in the scaled unknowns u = (vx, vy, ρω) started
from the equivalent symmetric disc (same M, I, friction and mean support radius), with
goal-scale continuation as a fallback, over the rotation branches θ + 2πk that can be
cheapest; the least kinetic energy wins.  Its first Jacobian is the disc's (no slide,
:func:`disc_jacobian`), later ones finite differences; its stages slide at tolerances 1e-6,
1e-8 and finally 1e-11 (:data:`LADDER`), so only the last one or two slides are accurate
ones, and a branch whose energy is clearly above the other's is dropped before it is polished.
A goal near one solved before (:class:`RecentRoots`: a re-plan, a chain's next strike)
starts instead from that root's predictor step, with its Jacobian, at the stage the
predictor already meets.
"""
from __future__ import annotations

from collections import deque
import math
import threading

import numpy as np

from .slide import LOOSE, rest_jacobian, slide, TOL
from .. import validate as check
from ..body import kinetic_energy
from ..geometry import TWO_PI, wrap_angle

__all__ = ['ADMIT', 'LADDER', 'NEAR_ROOT', 'NOISE', 'RECENT_ROOTS', 'RecentRoots',
           'disc_jacobian', 'guess', 'newton', 'remember', 'residual', 'scaled_jacobian',
           'solve_branch', 'solve_inverse']

#: Newton stages (slide tolerance, residual target per metre of goal): cheap slides while far.
LADDER = ((1e-6, 1e-5), (LOOSE, 1e-7), (TOL, 2e-11))
#: Residual per metre of goal within which a loose root is judged by ``admissible``.
ADMIT = 1e-6
#: After the first stage a root is judged early, its neighbourhood of this radius [of |u|]
#: refused as a whole, when the Newton step left is within EARLY_STEP |u| (:func:`newton`).
EARLY_WITHIN, EARLY_STEP = 1e-3, 1e-4
#: A loose stage's noise floor per metre of goal, in units of its slide tolerance: slides at
#: 1e-6 miss by up to ~1e-5 m over the spread of shapes and twists.
NOISE = 100.0
#: Roots an object (with its friction copies) remembers, :class:`RecentRoots`.
RECENT_ROOTS = 8
#: Largest miss of a remembered root's goal, per metre of goal, that Newton starts from.
NEAR_ROOT = 0.25


class RecentRoots:
    """
    The last :data:`RECENT_ROOTS` inverse slides solved for one object and its friction copies.

    Each root: the goal (x, y, ρθ) [m] it reaches, μ g [m/s²], its scaled unknowns
    u = (vx, vy, ρω) and the Jacobian ∂(x, y, ρθ)/∂u there.  A re-plan asks nearly what a
    plan solved: a chain's next leg from where its last strike left the object, or the same
    goal after the friction estimate moved.  Newton then starts from the nearest root, one
    predictor step along its Jacobian, and keeps that Jacobian: a few slides where the
    equivalent disc's guess needs about ten.  A root serves any μ exactly: scaling μ g by c
    and the twist by √c keeps every rest pose (:meth:`.chain.StrikeTable.speed_factor`).
    The root found is the same to the inverse's tolerance.  Thread-safe (a report's analysis
    solves alongside the planner).
    """

    def __init__(self):
        self._roots = deque(maxlen=RECENT_ROOTS)
        self._lock = threading.Lock()

    def put(self, goal, mu_g, u, jac):
        """
        Remember the root u (scaled) of ``goal`` (x, y, ρθ) [m] at ``mu_g`` [m/s²].

        Raises ValueError (TypeError) naming what is not finite, positive or of its shape.
        """
        root = (_vector('root goal', goal, (3,)), check.positive('root mu_g', mu_g, 'm/s²'),
                _vector('root unknowns', u, (3,)), _vector('root Jacobian', jac, (3, 3)))
        with self._lock:
            self._roots.append(root)

    def start(self, goal, mu_g, scale):
        """
        Return (u, Jacobian, miss [m]) to start Newton on ``goal`` (x, y, ρθ) at ``mu_g``, or None.

        From the root nearest the goal among those within :data:`NEAR_ROOT` × ``scale`` [m]:
        its predictor step, scaled to the friction asked (u ∝ √(μ g) reaches the same rest
        pose, so the Jacobian ∝ 1 / √(μ g)).
        """
        goal = np.asarray(goal, dtype=float)
        best, best_miss = None, NEAR_ROOT * scale
        with self._lock:
            roots = list(self._roots)
        for root in roots:
            miss = float(np.linalg.norm(goal - root[0]))
            if miss <= best_miss:
                best, best_miss = root, miss
        if best is None:
            return None
        g, mg, u, jac = best
        try:
            step = np.linalg.solve(jac, goal - g)
        except np.linalg.LinAlgError:
            return None
        if not np.linalg.norm(step) <= 0.5 * np.linalg.norm(u):
            return None         # a step the root's Jacobian cannot be trusted for
        f = math.sqrt(mu_g / mg)
        return [float(v) for v in f * (u + step)], jac / f, best_miss

    def clear(self):
        """Forget every root (a benchmark timing a cold inverse clears it first)."""
        with self._lock:
            self._roots.clear()


def _vector(name, value, shape):
    """Return ``value`` as a finite float array of ``shape``, or raise naming it."""
    arr = check.real_array(name, value)
    if arr.shape != shape:
        raise ValueError(f'{name} must have shape {shape}; got {arr.shape}')
    return arr


def scaled_jacobian(obj, jac):
    """Return ∂(x, y, θ)/∂(vx, vy, ω) of a rest pose as ∂(x, y, ρθ)/∂(vx, vy, ρω)."""
    return jac * np.array([[1.0, 1.0, 1.0 / obj.rho], [1.0, 1.0, 1.0 / obj.rho],
                           [obj.rho, obj.rho, 1.0]])


def remember(obj, twist, rest, jac):
    """
    Remember that ``twist`` (vx, vy, ω) slides ``obj`` to ``rest`` (x, y, θ), θ literal.

    ``jac`` is ∂rest/∂twist there (:func:`.slide.rest_jacobian`); an object without
    ``recent_roots`` remembers nothing.
    """
    roots = getattr(obj, 'recent_roots', None)
    if roots is not None:
        roots.put((rest[0], rest[1], obj.rho * rest[2]), obj.mu_g,
                  (twist[0], twist[1], obj.rho * twist[2]), scaled_jacobian(obj, jac))


def _energy(obj, u):
    """Kinetic energy [J] of the scaled unknowns u = (vx, vy, ρω)."""
    return kinetic_energy(obj.mass, obj.mass, u[0], u[1], u[2])   # ½ I ω² = ½ M (ρω)²


def guess(obj, dist, heading, alpha):
    """
    Return the equivalent disc's twist for a slide ``dist`` [m] along ``heading`` [rad].

    Scaled unknowns (vx, vy, ρω) for the rotation ``alpha`` [rad]; the uncoupled closed
    forms (eqs. 27–28) when the disc has no answer.
    """
    try:
        v0, w0 = obj.equivalent_disc().solve_inverse(dist, alpha)
    except Exception:   # noqa: B902 - fall back to the uncoupled closed forms
        v0 = math.sqrt(2.0 * obj.mu_g * dist)
        w0 = math.copysign(math.sqrt(2.0 * obj.mu_g * obj.mass * obj.mean_support_radius
                                     * abs(alpha) / obj.inertia), alpha)
    return [v0 * math.cos(heading), v0 * math.sin(heading), obj.rho * w0]


def residual(obj, u, goal, tol=TOL):
    """Return the slide's miss (x, y, ρθ) [m] of the goal from the scaled unknowns u."""
    # Python floats: np.float64 arithmetic would make the unrolled integrator ~3x slower.
    r = slide(obj, float(u[0]), float(u[1]), float(u[2]) / obj.rho, None, tol)
    return [r.x - goal[0], r.y - goal[1], obj.rho * (r.theta - goal[2])]


def disc_jacobian(obj, u):
    """
    Jacobian of the equivalent disc's slide map at u = (vx, vy, ρω) (costs no slide).

    The disc goes straight along v, its distance D and rotation A from the symmetric
    table: (x, y, ρθ) = (D cos h, D sin h, ρ A), h the heading of v.  Central
    differences on it; the first Newton steps try it before any finite-difference slide.
    """
    disc = obj.equivalent_disc()
    jac = np.empty((3, 3))
    hk = 1e-6 * max(math.sqrt(sum(v * v for v in u)), 1e-9)

    def fmap(w):
        v = math.hypot(w[0], w[1])
        dist, rot = disc.slide(v, w[2] / obj.rho)
        c, s = (w[0] / v, w[1] / v) if v > 0.0 else (1.0, 0.0)
        return np.array([dist * c, dist * s, obj.rho * rot])
    for k in range(3):
        up, um = list(u), list(u)
        up[k] += hk
        um[k] -= hk
        jac[:, k] = (fmap(up) - fmap(um)) / (2.0 * hk)
    return jac


def _fd_jacobian(obj, u, goal, r, slide_tol):
    """Jacobian on loose slides (1e-4 relative error; two slides, :func:`.slide.rest_jacobian`)."""
    jac_tol = max(slide_tol, LOOSE)
    base = r if slide_tol == jac_tol else residual(obj, u, goal, jac_tol)
    rest = (base[0] + goal[0], base[1] + goal[1], base[2] / obj.rho + goal[2])
    return scaled_jacobian(obj, rest_jacobian(obj, *_twist(obj, u), rest, jac_tol))


def _first_jacobian(obj, u, goal, r, slide_tol):
    """Return the equivalent disc's Jacobian, or finite differences where there is no disc."""
    try:
        return disc_jacobian(obj, u)
    except ValueError:      # κ of the disc beyond the symmetric tables (a barbell's q ≲ 1e-4)
        return _fd_jacobian(obj, u, goal, r, slide_tol)


def _line_search(obj, u, step, goal, nr, slide_tol):
    """
    Return (u, residual, |residual|) of the first halving of ``step`` that descends, or None.

    A step longer than u itself is first cut to |u|: a twist several times too fast slides
    for seconds (and a nearly singular Jacobian asks for one).
    """
    size, length = math.sqrt(sum(v * v for v in u)), math.sqrt(sum(v * v for v in step))
    lam = min(1.0, size / length) if length > 0.0 else 1.0
    for _ in range(12):
        un = [u[k] + lam * step[k] for k in range(3)]
        rn = residual(obj, un, goal, slide_tol)
        nn = math.sqrt(sum(v * v for v in rn))
        if nn < nr:
            return un, rn, nn
        lam *= 0.5
    return None


def newton(obj, u, goal, scale, bound=math.inf, max_iter=40, admissible=None, jac=None,
           ladder=LADDER):
    """
    Damped Newton with Broyden updates in the scaled unknowns u = (vx, vy, ρω).

    The stages of ``ladder`` (:data:`LADDER` or its tail) share one Jacobian: ``jac`` if
    given (a remembered root's), else the equivalent disc's, then finite differences on loose
    slides when it fails to descend.  Each stage slides at its tolerance until the residual is
    within its target times the goal ``scale`` [m] or stops falling (its noise floor: no
    descent along a fresh Newton step, or, within :data:`NOISE` × its tolerance of the goal
    scale, a step that keeps over half of the residual); the last, accurate one then takes
    one or two iterations.
    An iterate whose energy is clearly above ``bound`` [J] (another branch's) is given up, and
    so is one that ``admissible`` refuses before the accurate stage: the loose stages leave
    the twist within ~1e-7 of its root, so what it refuses with a margin the accurate slides
    cannot bring back (a strike's cone, say).  ``admissible(twist, within=None)`` (None: any)
    says whether the twist (vx, vy, ω) or one within ``within`` |u| of it (None: its own
    margin, ≤ EARLY_STEP) is admissible; it is asked first after the first stage
    (:func:`_refused_early`).  A start already near its root (a ladder of the accurate
    stage alone) is judged at its root.
    Returns (u, |residual|, Jacobian), the residual infinite when given up.
    """
    tried_disc, fresh, nr, judged = jac is not None, False, math.inf, admissible is None
    r = None
    for slide_tol, target in ladder:
        if slide_tol == LOOSE and not judged and r is not None and jac is not None \
                and _refused_early(obj, u, r, jac, admissible):
            return u, math.inf, jac     # far outside: refused before any loose slide
        # Only a twist the loose stages brought near its root is judged (else continuation).
        if slide_tol == TOL and not judged and nr <= ADMIT * scale:
            if not admissible(_twist(obj, u)):
                return u, math.inf, jac
            judged = True
        target *= scale
        r = residual(obj, u, goal, slide_tol)
        nr = math.sqrt(sum(v * v for v in r))
        for _ in range(max_iter):
            # The energy is known to about the relative residual (distance ∝ speed²):
            # give up once even 3x that margin cannot bring it under the bound.
            if _energy(obj, u) > bound * (1.0 + 3.0 * nr / scale + 1e-6):
                return u, math.inf, jac
            if nr <= target:
                break
            if jac is None and not tried_disc:
                jac, fresh, tried_disc = _first_jacobian(obj, u, goal, r, slide_tol), False, True
            elif jac is None:
                jac, fresh = _fd_jacobian(obj, u, goal, r, slide_tol), True
            else:
                fresh = False
            try:
                step = -np.linalg.solve(jac, r)
            except np.linalg.LinAlgError:
                break
            found = _line_search(obj, u, step, goal, nr, slide_tol)
            if found is None:
                if fresh:
                    break       # no descent even along a fresh Newton step: noise floor
                jac = None
                continue
            un, rn, nn = found
            dx = np.array(un) - u
            df = np.array(rn) - r
            jac = jac + np.outer(df - jac @ dx, dx) / float(dx @ dx)
            creep = nn > 0.5 * nr
            u, r, nr = un, rn, nn
            if creep and slide_tol != TOL and nr <= NOISE * slide_tol * scale:
                break   # creeping down within this stage's own noise: on to finer slides
    if not judged and nr <= ADMIT * scale and not admissible(_twist(obj, u)):
        return u, math.inf, jac
    return u, nr, jac


def _refused_early(obj, u, r, jac, admissible):
    """
    Whether ``admissible`` refuses every twist within EARLY_WITHIN |u| of a first-stage root.

    Asked only when the Newton step left, |J⁻¹ r|, is within EARLY_STEP |u|: the root then
    lies well inside that neighbourhood, and so does any twist the judgment of the loose root
    (within its own margin ≤ EARLY_STEP |u|) would admit, where the edge of the admissible
    twists is flat on that scale.  A root refused here (a strike far outside the cone) saves
    the loose stage's slides.
    """
    try:
        left = float(np.linalg.norm(np.linalg.solve(jac, r)))
    except np.linalg.LinAlgError:
        return False
    if not left <= EARLY_STEP * math.sqrt(sum(v * v for v in u)):
        return False
    return not admissible(_twist(obj, u), EARLY_WITHIN)


def _twist(obj, u):
    """Body twist (vx, vy [m/s], ω [rad/s]) of the scaled unknowns u = (vx, vy, ρω)."""
    return [float(u[0]), float(u[1]), float(u[2]) / obj.rho]


def solve_branch(obj, gx, gy, alpha, bound=math.inf, admissible=None):
    """
    Return the twist (vx, vy, ω) reaching (gx, gy) [m] turning by ``alpha`` [rad], or None.

    None when the branch is dearer than ``bound`` [J], when ``admissible`` refuses it
    (:func:`newton`) or when neither Newton from the disc guess nor its continuation in the
    size of the goal converges.
    """
    dist, heading = math.hypot(gx, gy), math.atan2(gy, gx)
    scale = max(dist, obj.rho * abs(alpha))
    tol = 2e-11 * scale         # a few times the slide's own accuracy
    goal = (gx, gy, alpha)
    warm = _from_root(obj, goal, scale, bound, admissible)
    if warm is not None and math.isinf(warm[1]):
        return None             # dearer than the branch already solved, or refused
    u, nr, jac = warm if warm is not None and warm[1] <= tol else \
        newton(obj, guess(obj, dist, heading, alpha), goal, scale, bound, admissible=admissible)
    if math.isinf(nr):
        return None
    if nr > tol:
        # Continuation in the size of the goal from where the disc guess is good.
        u = None
        prev = None
        for f in (0.05, 0.15, 0.3, 0.5, 0.75, 1.0):
            g = (f * gx, f * gy, f * alpha)
            start = guess(obj, f * dist, heading, f * alpha) if u is None else \
                [v * math.sqrt(f / prev) for v in u]
            u, nr, jac = newton(obj, start, g, f * scale)
            if nr > 1e-9 * f * scale:
                return None
            prev = f
    roots = getattr(obj, 'recent_roots', None)
    if roots is not None and jac is not None:
        roots.put((gx, gy, obj.rho * alpha), obj.mu_g, u, jac)
    return _twist(obj, u)


def _from_root(obj, goal, scale, bound, admissible):
    """
    Newton (u, |residual|, Jacobian) from the nearest remembered root, or None if none is near.

    It skips the stages the predictor already meets: it leaves about q² + 10⁻⁴ q of the goal
    scale for a root q goal scales away (curvature, and a Jacobian of loose slides); None too
    when the first slide misses by ten times that (and by 1e-6 of the goal scale).
    """
    roots = getattr(obj, 'recent_roots', None)
    start = None if roots is None else \
        roots.start((goal[0], goal[1], obj.rho * goal[2]), obj.mu_g, scale)
    if start is None:
        return None
    u, jac, miss = start
    q = miss / scale
    expected = q * q + 1e-4 * q
    k = 0
    while k < len(LADDER) - 1 and expected <= LADDER[k][1]:
        k += 1
    try:
        # A start far from what its root promises (a false root, put by hand) is not followed:
        # from it the accurate stage would slide wild twists.  Newton's first slide is this one.
        r = residual(obj, u, goal, LADDER[k][0])
        if not math.sqrt(sum(v * v for v in r)) <= max(10.0 * expected, 1e-6) * scale:
            return None
        return newton(obj, u, goal, scale, bound, admissible=admissible, jac=jac,
                      ladder=LADDER[k:])
    except (ArithmeticError, ValueError):
        return None     # a root that was none (a slide it cannot follow): start as if cold


def _branches(obj, gx, gy, base):
    """Return the rotations to solve: θ, and the other turn (first if the disc rates it less)."""
    other = base - math.copysign(TWO_PI, base)
    # The far turn only when the equivalent disc says it may be cheaper (20 % margin
    # for the asymmetry), and the one it rates cheaper first: the other is polished
    # only if it still undercuts it after the loose Newton stage.
    e_near = _energy(obj, guess(obj, math.hypot(gx, gy), 0.0, base))
    e_far = _energy(obj, guess(obj, math.hypot(gx, gy), 0.0, other))
    if e_far < 1.2 * e_near:
        return [base, other] if e_near <= e_far else [other, base]
    return [base]


def solve_inverse(obj, x, y, theta, branches=True, admissible=None):
    """
    Least-energy body twist (vx, vy [m/s], ω [rad/s]) that slides the object to (x, y, θ).

    Goal in the body frame of the start pose [m, rad].  With ``branches`` the rotation is
    taken modulo 2π and the branches θ + 2πk that can be cheapest (the nearest turn each
    way) are solved, keeping the least kinetic energy M|v|²/2 + Iω²/2; otherwise θ is the
    literal rotation.  ``admissible`` (a predicate on twists, see :func:`newton`) drops the
    branches it refuses before they are polished; when it refuses the only branch solved,
    the other turn is solved too.  Raises ValueError when no twist reaches the goal (or none
    that ``admissible`` takes).
    """
    gx, gy, gth = check.real('x', x), check.real('y', y), check.real('theta', theta)
    base = wrap_angle(gth) if branches else gth
    if gx == 0.0 and gy == 0.0 and base == 0.0:
        return 0.0, 0.0, 0.0
    if base == 0.0:
        # Pure translation: straight, eq. 27 (any other branch turns a full 2π more).
        d = math.hypot(gx, gy)
        v0 = math.sqrt(2.0 * obj.mu_g * d)
        return v0 * gx / d, v0 * gy / d, 0.0
    turns = _branches(obj, gx, gy, base) if branches else [base]
    best = _least_energy(obj, gx, gy, turns, admissible)
    if best is None and branches and admissible is not None and len(turns) == 1:
        # The nearest turn refused: the other way round may be admissible, at any energy.
        best = _least_energy(obj, gx, gy, [base - math.copysign(TWO_PI, base)], admissible)
    if best is None:
        refused = '' if admissible is None else ', or refused,'
        raise ValueError(f'no initial twist slides the object to the goal '
                         f'(x={gx:.6g} m, y={gy:.6g} m, theta={gth:.6g} rad): the Newton '
                         f'iteration and its continuation failed{refused} on every rotation '
                         f'branch')
    return tuple(best[1])


def _least_energy(obj, gx, gy, turns, admissible):
    """(energy [J], twist) of the cheapest of the rotations ``turns`` solved, or None."""
    best = None
    for a in turns:
        sol = solve_branch(obj, gx, gy, a, math.inf if best is None else best[0], admissible)
        if sol is None:
            continue
        e = _energy(obj, [sol[0], sol[1], obj.rho * sol[2]])
        if best is None or e < best[0]:
            best = (e, sol)
    return best
