"""
Forward and inverse sliding of non-symmetric planar objects (the open problem of paper §5.1).

Frames and units: SI, radians.  The body frame (REP-103: x forward, y left, yaw CCW) has its
origin at the centre of mass C; ``slide`` takes the twist (vx, vy, ω) just after the strike in
the body frame of the start pose and returns the rest pose (x, y, θ) of C in that same frame.

Equations of motion (body frame; F, τ from :mod:`planar_friction`, homogeneous of degree 0)::

    M (dv/dt + ω ẑ × v) = F(v, ω),        I dω/dt = τ(v, ω).

Unlike the symmetric case (§3) the rest pose is not homogeneous of degree two in the twist:
the Coriolis term ω ẑ × v (the body turning under the velocity) is quadratic.

Time-rescaled variable (why the approach to rest costs nothing).  With ρ = √(I/M) the radius of
gyration, z = (vx, vy, ρ ω) and λ = |z| = √(2 E / M), the friction power gives
dλ/dt = −μ g ψ(d), ψ = Σ w_i |u_i| / λ > 0 for the direction d = z/λ.  In σ = −ln(λ/λ0)::

    dd/dσ = d + [a(d) + ε e^{−2σ} (d3 d2, −d3 d1, 0)] / ψ(d),      a = (F/μMg, τ/(μMg ρ))
    d(x, y)/dσ = (λ0²/μg) e^{−2σ} R(θ) (d1, d2) / ψ,   dθ/dσ = ε e^{−2σ} d3 / ψ,
    dt/dσ = (λ0/μg) e^{−σ} / ψ,                            ε = λ0² / (μ g ρ).

The flow is smooth in σ (the direction settles exponentially while the pose increments decay
like e^{−2σ}), so an adaptive Dormand–Prince 8(5,3) integration on σ ∈ [0, 14] followed by the
analytic tail ∫ e^{−2σ} dσ with the direction frozen (relative remainder < e^{−28}) is exact to
the integrator tolerance.  The integrator (coefficients of Hairer, Nørsett & Wanner, written
out below) is unrolled into straight-line Python floats with the wrench evaluated per stage: in
closed form for point supports and, for polygons, in closed form for ICRs within 25 bounding
radii and from the far-field table beyond (:class:`WrenchTable`).

Sticking (point supports).  A point's slip velocity reaches zero linearly in time while the
body pivots about it; the step size is capped at 0.9 of the predicted time to stick (0.97 once
the slip is below 0.05 λ), the last ≤ max(1e-7, 100× the direction error the step control
allows there) of slip velocity is closed by an Euler step, and then the pivot mode is exact:
rotation about the stuck point p with I_p dω/dt = −μ M g sign(ω) Σ_{j≠p} w_j |r_j − r_p|,
I_p = I + M |r_p|², while the static force it needs, S = M(−ω̇ ẑ × r_p + ω² r_p) − F',
stays within μ w_p M g.  |S| is convex in ω², so it is checked at entry and at rest; a re-slip
point is the root of |S(ω²)| = μ w_p M g, after which sliding resumes with the point slipping
in the consistent direction (:meth:`PlanarObject._reslip_direction`), integrated in ln|slip|
until the slip reaches 1e-3 λ.  For the point-mass barbell S is purely centripetal and falls
with ω, so a point that sticks stays stuck; one whose centripetal demand exceeds its friction
at the moment it would stick (a strike near the centre of percussion) slips through, and that
nearly-stuck radial slide is stiff (hundreds of steps; see the benchmark's notes).

Kinks (polygons).  Where the ICR crosses an edge the wrench is only C¹ (its second
derivative is log-singular there), which an 8th-order step straddles at a loss of accuracy
and of rejected steps.  In the direction d the ICR c = ρ (−d2, d1)/d3 lies on edge k's line
where the linear form n_k · d vanishes, so each step that changes its sign inside the edge
segment is cut to end just past the crossing (cubic Hermite root on the step's end values
and slopes), and the next step starts on the smooth side.

The inverse (``solve_inverse``) is a damped Newton/Broyden iteration in (vx, vy, ρω) started
from the equivalent symmetric disc (same M, I, friction and mean support radius, via
:class:`SlidingObject`), with goal-scale continuation as a fallback, over the rotation
branches θ + 2πk that can be cheapest; the least kinetic energy wins.  Its first Jacobian is
the disc's (no slide), later ones finite differences; its stages slide at tolerances 1e-6,
1e-8 and finally 1e-11 (``_LADDER``), so only the last one or two slides are accurate ones,
and a branch whose energy is clearly above the other's is dropped before it is polished.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .friction import (
    _icr_integrals, point_wrench, polygon_area, polygon_centroid, polygon_edges,
    polygon_is_simple, polygon_polar_moment, polygon_wrench, WrenchTable)

__all__ = ['PlanarObject', 'PlanarSlide', 'LateralFriction', 'check_real']

_TWO_PI = 2.0 * math.pi
_SIGMA_END = 14.0           # e^{−2σ} = 7e-13 of the pose increments are left to the tail
_STICK = 1e-7               # slip speed (in units of λ) below which a point is taken as stuck
_NUDGE = 1e-9               # slip speed given to a point that must re-slip
_TOL = 1e-11                # integrator tolerance on the scaled state (all components O(1))
_LOOSE = 1e-8               # tolerance of the slides behind finite-difference Jacobians
#: Newton stages (slide tolerance, residual target per metre of goal): cheap slides while far.
_LADDER = ((1e-6, 1e-5), (_LOOSE, 1e-7), (_TOL, 2e-11))
_GROW_TO = 1e-3             # re-slip: integrate in ln|slip| until the slip speed reaches this
_NEAR_STICK = 0.05          # stick approach: integrate in −ln|slip| below this slip speed
_STICK_MAX = 1e-4           # largest slip speed ever taken as stuck (loose tolerances, late σ)

# Dormand–Prince 8(5,3) (DOP853) coefficients: E. Hairer, S. P. Nørsett, G. Wanner, "Solving
# Ordinary Differential Equations I", 2nd ed., Springer 1993, §II.10, as in Hairer's dop853.f
# (stages 1–12; the dense-output stages are not needed).  Rows: {stage j: a_ij}.
_C = (0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
      0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6,
      0.8571428571428571, 1.0)
_A = (
    {},
    {0: 0.05260015195876773},
    {0: 0.0197250569845379, 1: 0.0591751709536137},
    {0: 0.02958758547680685, 2: 0.08876275643042054},
    {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    {0: 0.03709200011850479, 3: 0.17038392571223998, 4: 0.10726203044637328,
     5: -0.015319437748624402, 6: 0.008273789163814023},
    {0: 0.6241109587160757, 3: -3.3608926294469414, 4: -0.868219346841726,
     5: 27.59209969944671, 6: 20.154067550477894, 7: -43.48988418106996},
    {0: 0.47766253643826434, 3: -2.4881146199716677, 4: -0.590290826836843,
     5: 21.230051448181193, 6: 15.279233632882423, 7: -33.28821096898486,
     8: -0.020331201708508627},
    {0: -0.9371424300859873, 3: 5.186372428844064, 4: 1.0914373489967295,
     5: -8.149787010746927, 6: -18.52006565999696, 7: 22.739487099350505,
     8: 2.4936055526796523, 9: -3.0467644718982196},
    {0: 2.273310147516538, 3: -10.53449546673725, 4: -2.0008720582248625,
     5: -17.9589318631188, 6: 27.94888452941996, 7: -2.8589982771350235,
     8: -8.87285693353063, 9: 12.360567175794303, 10: 0.6433927460157636},
)
_B = {0: 0.054293734116568765, 5: 4.450312892752409, 6: 1.8915178993145003,
      7: -5.801203960010585, 8: 0.3111643669578199, 9: -0.1521609496625161,
      10: 0.20136540080403034, 11: 0.04471061572777259}
#: 5th-order and 3rd-order error estimators (dop853.f ER and BHH terms, as E5/E3).
_E5 = {0: 0.01312004499419488, 5: -1.2251564463762044, 6: -0.4957589496572502,
       7: 1.6643771824549864, 8: -0.35032884874997366, 9: 0.3341791187130175,
       10: 0.08192320648511571, 11: -0.022355307863886294}
_E3 = {0: -0.18980075407240762, 5: 4.450312892752409, 6: 1.8915178993145003,
       7: -5.801203960010585, 8: -0.4226823213237919, 9: -0.1521609496625161,
       10: 0.20136540080403034, 11: 0.02265179219836082}
_STEPS = {}


def _dop853_step(n):
    """
    One DOP853 step for n components, unrolled into straight-line Python (built once per n).

    ``step(rhs, t, y, k0, h)`` returns (y1, f(t + h, y1), ε5, ε3) with ε = Σ_j E_j k_j per
    component (the caller scales them into the error norm of Hairer's dop853).  Unrolled
    float arithmetic avoids ~40 µs of small-array overhead per step.
    """
    fn = _STEPS.get(n)
    if fn is not None:
        return fn
    comp = range(n)

    def comb(coef, m):
        return ' + '.join(f'{c!r} * k{j}_{m}' for j, c in coef.items())
    lines = ['def step(rhs, t, y, k0, h):',
             f'    {", ".join(f"y_{m}" for m in comp)}, = y',
             f'    {", ".join(f"k0_{m}" for m in comp)}, = k0']
    for i in range(1, 12):
        args = ', '.join(f'y_{m} + h * ({comb(_A[i], m)})' for m in comp)
        lines.append(f'    {", ".join(f"k{i}_{m}" for m in comp)}, = '
                     f'rhs(t + {_C[i]!r} * h, [{args}])')
    lines.append(f'    y1 = [{", ".join(f"y_{m} + h * ({comb(_B, m)})" for m in comp)}]')
    lines.append('    return (y1, rhs(t + h, y1), '
                 f'[{", ".join(comb(_E5, m) for m in comp)}], '
                 f'[{", ".join(comb(_E3, m) for m in comp)}])')
    scope = {}
    exec(compile('\n'.join(lines), '<dop853>', 'exec'), scope)  # noqa: S102 - fixed source
    fn = _STEPS[n] = scope['step']
    return fn


class _EtaBreak(Exception):
    """The slip speed of the tracked point stopped being monotonic (leave the ln-slip mode)."""


def check_real(name, value):
    """Return a finite real as float; TypeError for non-numbers/bools, ValueError if NaN/inf."""
    real = (int, float, np.integer, np.floating)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, real):
        raise TypeError(f'{name} must be a real number; got {value!r} ({type(value).__name__})')
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f'{name} must be finite; got {value!r}')
    return v


def _check_positive(name, value):
    v = check_real(name, value)
    if v <= 0.0:
        raise ValueError(f'{name} must be > 0; got {value!r}')
    return v


def _wrap(a):
    w = math.remainder(a, _TWO_PI)
    return math.pi if w == -math.pi else w


@dataclass(frozen=True)
class PlanarSlide:
    """Outcome of one slide, in the body frame of the start pose."""

    x: float            #: rest position of the centre of mass [m]
    y: float            #: [m]
    theta: float        #: rest yaw relative to the start [rad], CCW positive
    duration: float     #: time to rest [s]
    pivot: int          #: index of the support point the slide ended pivoting on, or −1
    steps: int          #: accepted integrator steps (cost indicator)


@dataclass(frozen=True)
class LateralFriction:
    """
    How much the friction pushes sideways during a slide (what the symmetric model ignores).

    Frames: the body frame of the start pose.  ``drift`` is the signed offset [m] of the rest
    position from the line of the initial velocity (positive to its left); ``symmetric`` is
    the equivalent disc's straight prediction (distance [m], rotation [rad]) for the same
    initial speed and spin.
    """

    max_ratio: float        #: max |F⊥| / |F| along the slide (F⊥ ⟂ to the CoM velocity)
    mean_ratio: float       #: time average of |F⊥| / |F|
    drift: float            #: [m] lateral offset of the rest position from the initial line
    along: float            #: [m] rest position along the initial velocity
    theta: float            #: [rad] rest yaw
    symmetric: tuple        #: (distance [m], rotation [rad]) of the equivalent disc
    time: np.ndarray        #: [s] sample times
    ratio: np.ndarray       #: |F⊥| / |F| at the samples


class PlanarObject:
    """
    A rigid planar object sliding on a table with Coulomb friction μ (paper §5.1).

    Build with :meth:`barbell` or :meth:`polygon`.  Attributes (SI): ``mass`` [kg],
    ``inertia`` [kg m²] about the centre of mass, ``friction`` μ, ``gravity`` [m/s²],
    ``radius`` [m] (largest distance of the boundary from the centre of mass), ``rho`` [m]
    (radius of gyration √(I/M)), ``kind`` ('barbell' | 'polygon').  Body frame REP-103 with
    the origin at the centre of mass.
    """

    def __init__(self, kind, mass, inertia, friction, gravity, points=None, weights=None,
                 vertices=None, end_radius=None):
        self.kind = kind
        self.mass = _check_positive('mass', mass)
        self.inertia = _check_positive('inertia', inertia)
        self.friction = _check_positive('friction', friction)
        self.gravity = _check_positive('gravity', gravity)
        self.rho = math.sqrt(self.inertia / self.mass)
        self.mu_g = self.friction * self.gravity
        self.points = None if points is None else np.asarray(points, dtype=float)
        self.weights = None if weights is None else np.asarray(weights, dtype=float)
        self.vertices = None if vertices is None else np.asarray(vertices, dtype=float)
        self.end_radius = end_radius
        if kind == 'polygon':
            self.area = polygon_area(self.vertices)
            self.radius = float(np.max(np.hypot(self.vertices[:, 0], self.vertices[:, 1])))
            self.mean_support_radius = float(_icr_integrals(self.vertices, (0.0, 0.0))[0]
                                             / self.area)
            self._table = None
            # The ICR c = ρ (−d2, d1)/d3 lies on edge k's line where n_k · d = 0 (linear in the
            # direction d): per edge n_k, its start a, unit tangent t and length.
            self._kinks = []
            for ax, ay, tx, ty, cross, _, ln in polygon_edges(self.vertices):
                self._kinks.append((-self.rho * tx, -self.rho * ty, -cross, ax, ay, tx, ty, ln))
        else:
            r = np.hypot(self.points[:, 0], self.points[:, 1])
            self.radius = float(np.max(r) + end_radius)
            self.mean_support_radius = float(np.sum(self.weights * r))
            self._pts = [(float(x) / self.rho, float(y) / self.rho, float(w))
                         for (x, y), w in zip(self.points, self.weights)]
            self._kinks = []
        self._disc = None

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def barbell(cls, mass, length, mass_ratio=0.5, end_radius=0.02, friction=0.25,
                gravity=9.81):
        """
        Two point masses on a massless rod along body x (the paper's §5.1 barbell).

        ``mass_ratio · mass`` [kg] sits at the +x end, at x = (1 − mass_ratio)·length [m], the
        rest at x = −mass_ratio·length, so the centre of mass is the origin.  The normal force
        acts at the two points (weights = mass fractions); the contact geometry for strikes is
        two end discs of radius ``end_radius`` [m] around them.  Inertia is that of the point
        masses alone, I = M q (1 − q) L² (q = mass_ratio): the discs carry no mass.
        """
        mass = _check_positive('mass', mass)
        length = _check_positive('length', length)
        q = check_real('mass_ratio', mass_ratio)
        if not 0.0 < q < 1.0:
            raise ValueError(f'mass_ratio must be in (0, 1); got {mass_ratio!r}')
        end_radius = _check_positive('end_radius', end_radius)
        if end_radius >= 0.5 * length:
            raise ValueError(f'end_radius must be < length/2 = {0.5 * length} m so the end discs '
                             f'do not overlap; got {end_radius!r}')
        pts = [(-q * length, 0.0), ((1.0 - q) * length, 0.0)]
        inertia = mass * q * (1.0 - q) * length * length
        obj = cls('barbell', mass, inertia, friction, gravity, points=pts, weights=[1.0 - q, q],
                  end_radius=end_radius)
        obj.length, obj.mass_ratio = length, q
        return obj

    @classmethod
    def polygon(cls, vertices, mass, friction=0.25, inertia=None, gravity=9.81):
        """
        Build a uniform-pressure simple polygon, convex or not, from body-frame vertices [m].

        The area centroid must be the origin (the centre of mass).  ``inertia=None`` [kg m²]
        means a uniform lamina, I = (M/A) ∫ |r|² dA (closed form).  Either vertex orientation
        is accepted; self-intersecting polygons and fewer than 3 vertices are rejected.
        """
        try:
            raw = list(vertices)
        except TypeError:
            raise TypeError(f'vertices must be a sequence of (x, y) points; got {vertices!r}')
        if len(raw) < 3:
            raise ValueError(f'vertices must hold at least 3 points; got {len(raw)}')
        pts = []
        for k, v in enumerate(raw):
            try:
                x, y = v
            except (TypeError, ValueError):
                raise ValueError(f'vertices[{k}] must be an (x, y) pair; got {v!r}')
            pts.append((check_real(f'vertices[{k}].x', x), check_real(f'vertices[{k}].y', y)))
        p = np.array(pts)
        size = float(np.max(np.hypot(p[:, 0], p[:, 1])))
        area = polygon_area(p)
        if not polygon_is_simple(pts):
            raise ValueError('vertices must form a simple polygon (it self-intersects or '
                             'repeats a vertex)')
        if size == 0.0 or abs(area) <= 1e-12 * size * size:
            raise ValueError('vertices must enclose a non-zero area')
        if area < 0.0:
            p = p[::-1].copy()
            area = -area
        cx, cy = polygon_centroid(p)
        if math.hypot(cx, cy) > 1e-9 * size:
            raise ValueError(f'vertices must have their area centroid at the origin (the centre '
                             f'of mass); the centroid is at ({cx:.6g}, {cy:.6g}) m')
        mass = _check_positive('mass', mass)
        if inertia is None:
            inertia = mass * polygon_polar_moment(p) / area
        else:
            inertia = _check_positive('inertia', inertia)
        return cls('polygon', mass, inertia, friction, gravity, vertices=p)

    def with_friction(self, friction):
        """
        Return the same object on a surface of another μ.

        Shares the geometry, the far-field wrench table (per unit μMg, so independent of μ),
        the strike tables (which serve any μ, :meth:`StrikeTable.speed_factor`) and the
        equivalent disc's symmetric table: all are built here once, not in every copy.
        """
        friction = _check_positive('friction', friction)
        if self.kind == 'polygon':
            self.table
        self.__dict__.setdefault('_strike_tables', {})
        clone = object.__new__(PlanarObject)
        clone.__dict__.update(self.__dict__)
        clone.friction = friction
        clone.mu_g = friction * clone.gravity
        try:
            clone._disc = self.equivalent_disc().with_friction(friction)
        except ValueError:          # no disc for this shape: the inverse falls back without
            clone._disc = None
        return clone

    def __repr__(self):
        return (f'PlanarObject.{self.kind}(mass={self.mass}, inertia={self.inertia:.6g}, '
                f'friction={self.friction}, gravity={self.gravity}, radius={self.radius:.6g})')

    # -- geometry ---------------------------------------------------------------------------
    def outline(self, n=32):
        """
        Return a closed list of body-frame boundary points [m] for drawing.

        Polygon: its vertices, first repeated.  Barbell: the +x end circle, the rod, the −x end
        circle and back along the rod, as one polyline of ``n`` points per circle.
        """
        if self.kind == 'polygon':
            v = self.vertices.tolist()
            return [tuple(p) for p in v] + [tuple(v[0])]
        (x1, _), (x2, _) = self.points.tolist()
        r = self.end_radius
        out = []
        for k in range(n + 1):      # +x circle from its inner point, all the way round
            a = math.pi + _TWO_PI * k / n
            out.append((x2 + r * math.cos(a), r * math.sin(a)))
        for k in range(n + 1):      # −x circle from its inner point
            a = _TWO_PI * k / n
            out.append((x1 + r * math.cos(a), r * math.sin(a)))
        out.append(out[0])
        return out

    def inward_normal(self, pose, contact, tolerance):
        """
        Yaw [rad] of the inward boundary normal at a world contact point, or None off it.

        ``pose``: world pose (x [m], y [m], θ [rad]) of the object (a :class:`Pose2D` or a
        3-sequence); ``contact``: world point (x, y) [m]; ``tolerance`` [m]: the largest
        distance from the boundary accepted.  The normal is that of the nearest boundary
        point (:meth:`boundary_point`).  World frame, yaw CCW from +x.
        """
        found = self.boundary_point(pose, contact, tolerance)
        return None if found is None else found[1]

    def boundary_point(self, pose, contact, tolerance):
        """
        Nearest boundary point to a world contact point and its inward normal, or None.

        Returns ((x, y) [m], normal yaw [rad]) in the world frame, None when the contact is
        more than ``tolerance`` [m] off the boundary.  The normal is an edge's inward normal
        (the bisector of the two edge normals at a vertex) or, for a barbell, the direction
        to the centre of the nearest end disc.  Arguments as :meth:`inward_normal`; where a
        real striker meets an object whose pose it knows only to the tracker's accuracy.
        """
        if hasattr(pose, 'theta'):
            px, py, th = pose.x, pose.y, pose.theta
        else:
            px, py, th = pose
        px, py, th = check_real('pose x', px), check_real('pose y', py), \
            check_real('pose theta', th)
        cx, cy = check_real('contact x', contact[0]), check_real('contact y', contact[1])
        tol = check_real('tolerance', tolerance)
        if tol < 0.0:
            raise ValueError(f'tolerance must be ≥ 0; got {tolerance!r}')
        c, s = math.cos(th), math.sin(th)
        dx, dy = cx - px, cy - py
        bx, by = c * dx + s * dy, -s * dx + c * dy          # contact in the body frame
        if self.kind == 'polygon':
            v = self.vertices
            best, normal, corner, near = math.inf, None, None, None
            n_v = len(v)
            for k in range(n_v):
                ax, ay = v[k]
                ex, ey = v[(k + 1) % n_v][0] - ax, v[(k + 1) % n_v][1] - ay
                ln2 = ex * ex + ey * ey
                t = min(max(((bx - ax) * ex + (by - ay) * ey) / ln2, 0.0), 1.0)
                dist = math.hypot(ax + t * ex - bx, ay + t * ey - by)
                ln = math.sqrt(ln2)
                nk = (-ey / ln, ex / ln)                     # CCW: the left normal is inward
                if dist < best - 1e-15 * self.radius:
                    best, normal, near = dist, nk, (ax + t * ex, ay + t * ey)
                    end = 1e-9 * self.radius / math.sqrt(ln2)   # a vertex within 1e-9 R
                    corner = None if end < t < 1.0 - end else (k if t <= end else (k + 1) % n_v)
            if corner is not None:
                # At a vertex: the bisector of the inward normals of its two edges.
                k0, k1 = (corner - 1) % n_v, corner
                nsum = [0.0, 0.0]
                for k in (k0, k1):
                    ex, ey = v[(k + 1) % n_v][0] - v[k][0], v[(k + 1) % n_v][1] - v[k][1]
                    ln = math.hypot(ex, ey)
                    nsum[0] -= ey / ln
                    nsum[1] += ex / ln
                if math.hypot(*nsum) > 1e-12:
                    normal = tuple(nsum)
        else:
            r = self.end_radius
            best, normal, near = math.inf, None, None
            for qx, qy in self.points.tolist():
                ux, uy = qx - bx, qy - by
                dist = math.hypot(ux, uy)
                gap = abs(dist - r)
                if gap < best and dist > 0.0:
                    best, normal = gap, (ux, uy)
                    near = (qx - r * ux / dist, qy - r * uy / dist)
        if normal is None or best > tol:
            return None
        nx, ny = normal
        point = (px + c * near[0] - s * near[1], py + s * near[0] + c * near[1])
        return point, math.atan2(s * nx + c * ny, c * nx - s * ny)

    # -- friction -----------------------------------------------------------------------------
    @property
    def table(self):
        """Far-field wrench table of a polygon (built lazily once; ``None`` for point supports)."""
        if self.kind != 'polygon':
            return None
        if self._table is None:
            self._table = WrenchTable(self.vertices, self.rho)
        return self._table

    def wrench(self, vx, vy, omega):
        """Friction force (Fx, Fy) [N] and torque τ [N m] for body twists (vectorised, exact)."""
        tw = np.stack(np.broadcast_arrays(np.asarray(vx, dtype=float), np.asarray(vy, dtype=float),
                                          np.asarray(omega, dtype=float)), axis=-1)
        if self.kind == 'polygon':
            w = polygon_wrench(self.vertices, tw)
        else:
            w = point_wrench(self.points, self.weights, tw)
        scale = self.friction * self.mass * self.gravity
        return scale * w[..., 0], scale * w[..., 1], scale * w[..., 2]

    def _accel_fn(self):
        """Scalar (a1, a2, a3, ψ) of a unit direction d: the right-hand side's only physics."""
        if self.kind == 'polygon':
            return self.table.evaluate1
        pts = self._pts
        sqrt = math.sqrt

        def accel(d1, d2, d3):
            a1 = a2 = a3 = psi = 0.0
            for xr, yr, w in pts:
                qx, qy = d1 - d3 * yr, d2 + d3 * xr
                n = sqrt(qx * qx + qy * qy)
                if n > 0.0:
                    ex, ey = qx / n, qy / n
                    a1 -= w * ex
                    a2 -= w * ey
                    a3 -= w * (xr * ey - yr * ex)
                    psi += w * n
            return a1, a2, a3, psi
        return accel

    # -- forward ------------------------------------------------------------------------------
    def _twist(self, vx, vy, omega):
        return check_real('vx', vx), check_real('vy', vy), check_real('omega', omega)

    def slide(self, vx, vy, omega):
        """
        Return the rest pose (x, y [m], θ [rad]) after a start with body twist (vx, vy, ω).

        The twist is in m/s and rad/s.

        Frames: the body frame of the start pose, origin at the centre of mass.
        """
        r = self.slide_full(vx, vy, omega)
        return r.x, r.y, r.theta

    def slide_full(self, vx, vy, omega) -> PlanarSlide:
        """Rest pose, duration [s], final pivot and step count of a slide (see :meth:`slide`)."""
        vx, vy, omega = self._twist(vx, vy, omega)
        return self._slide(vx, vy, omega, None)

    def _slide(self, vx, vy, omega, record, tol=_TOL):
        mg = self.mu_g
        if omega == 0.0:
            speed2 = vx * vx + vy * vy
            if speed2 == 0.0:
                return PlanarSlide(0.0, 0.0, 0.0, 0.0, -1, 0)
            # Pure translation: the pressure centre is C, so no torque: straight, eq. 27.
            speed = math.sqrt(speed2)
            dist = 0.5 * speed / mg
            if record is not None:
                record.append(('translate', vx, vy, speed / mg))
            return PlanarSlide(dist * vx, dist * vy, 0.0, speed / mg, -1, 0)
        accel = self._accel_fn()
        x = y = th = t = 0.0
        tw = (vx, vy, omega)
        steps, pivot = 0, -1
        ignore, last = -1, math.inf
        # Slip / pivot phases.  Usually ≤ 3, but a fast-spinning barbell on a slippery surface
        # touches zero slip at an end every half turn and slips through (the centripetal
        # demand exceeds the friction), so the count grows like the number of turns (~1000
        # for μ = 0.001): no cap.  Every cycle ends the slide or lowers λ (an entry into a
        # pivot without a lower λ than the last one holds the point, see _pivot_phase).
        while True:
            lam = math.sqrt(tw[0] ** 2 + tw[1] ** 2 + (self.rho * tw[2]) ** 2)
            if lam == 0.0:
                break
            d = [tw[0] / lam, tw[1] / lam, self.rho * tw[2] / lam]
            res = self._slip_phase(accel, d, lam, record, ignore, tol)
            steps += res[5]
            c, s = math.cos(th), math.sin(th)
            x, y = x + c * res[0] - s * res[1], y + s * res[0] + c * res[1]
            th += res[2]
            t += res[3]
            stuck = res[4]
            if stuck is None:
                pivot = -1
                break
            i, d_end, lam_end = stuck
            # A re-slip that re-sticks its own point without one integrator step: at this
            # tolerance the slip cannot grow, so the point holds (no zero-progress cycle).
            hold = (i == ignore and res[5] == 0) or lam_end >= last
            last = lam_end
            out = self._pivot_phase(i, d_end, lam_end, record, tol, hold)
            c, s = math.cos(th), math.sin(th)
            x, y = x + c * out[0] - s * out[1], y + s * out[0] + c * out[1]
            th += out[2]
            t += out[3]
            if out[4] is None:
                pivot = i
                break
            tw = out[4]
            ignore = i          # the nudged point slips away: do not re-stick it at once
        return PlanarSlide(x, y, th, t, pivot, steps)

    def _slip_phase(self, accel, d, lam0, record, ignore=-1, tol=_TOL):
        """
        Integrate the slip dynamics in σ from direction d and energy speed λ0.

        Returns (x, y, θ, t, stuck, steps) in the frame of the phase start, where stuck is
        None (slid to rest) or (point index, direction, λ) at the moment a point stuck.

        Near a zero of a support point's slip speed q (in units of λ) Coulomb friction is stiff
        in σ (the slip direction turns on the scale q), so there the independent variable is
        changed to η = ∓ln q with σ carried as an extra state, dσ/dη = ∓1 / (d ln q/dσ): the
        approach to a stick (q → 0 linearly) and the start of a re-slip from a pivot (point
        ``ignore``, nudged to q = 1e-9) then take a few smooth steps instead of dozens.
        """
        mg, rho = self.mu_g, self.rho
        eps0 = lam0 * lam0 / (mg * rho)
        exp, cos, sin, sqrt, log = math.exp, math.cos, math.sin, math.sqrt, math.log
        pts = self._pts if self.kind != 'polygon' else ()
        step7, step8 = _dop853_step(7), _dop853_step(8)

        def rhs(sg, y):
            d1, d2, d3 = y[0], y[1], y[2]
            n = sqrt(d1 * d1 + d2 * d2 + d3 * d3)
            d1, d2, d3 = d1 / n, d2 / n, d3 / n
            a1, a2, a3, psi = accel(d1, d2, d3)
            inv = 1.0 / psi
            e1 = exp(-sg)
            e2 = e1 * e1
            cor = eps0 * e2
            g = e2 * inv
            th = eps0 * y[5]
            c, s = cos(th), sin(th)
            return [d1 + (a1 + cor * d3 * d2) * inv, d2 + (a2 - cor * d3 * d1) * inv,
                    d3 + a3 * inv, g * (c * d1 - s * d2), g * (s * d1 + c * d2), g * d3,
                    e1 * inv]

        def slip(y, f, i):
            """Slip speed q of point i and dq/dσ."""
            xr, yr, _ = pts[i]
            qx, qy = y[0] - y[2] * yr, y[1] + y[2] * xr
            qn = sqrt(qx * qx + qy * qy)
            if qn == 0.0:
                return 0.0, -1.0
            return qn, (qx * (f[0] - f[2] * yr) + qy * (f[1] + f[2] * xr)) / qn

        def eta_rhs(i, sgn):
            xr, yr, _ = pts[i]

            def fun(eta, z):
                f = rhs(z[7], z)
                qx, qy = z[0] - z[2] * yr, z[1] + z[2] * xr
                dl = (qx * (f[0] - f[2] * yr) + qy * (f[1] + f[2] * xr)) / (qx * qx + qy * qy)
                g = sgn / dl
                if not 0.0 < g < 1e3:
                    raise _EtaBreak
                f.append(1.0)
                return [v * g for v in f]
            return fun

        def crossed(y0, y1, skip):
            for i, (xr, yr, _) in enumerate(pts):
                if i == skip:
                    continue
                q0x, q0y = y0[0] - y0[2] * yr, y0[1] + y0[2] * xr
                q1x, q1y = y1[0] - y1[2] * yr, y1[1] + y1[2] * xr
                if q0x * q1x + q0y * q1y <= 0.0:
                    return True
            return False

        def error(y0, y1, e5, e3, h, sg):
            # Errors in the direction (and in σ, the η modes' extra state) matter only through
            # later pose increments ∝ e^{−2σ}.
            wd = tol * min(exp(2.0 * sg), 1e6)
            wt = tol * min(exp(sg), 1e6)
            s5 = s3 = 0.0
            for m in range(len(y0)):
                w = wd if m < 3 or m == 7 else (wt if m == 6 else tol)
                sc = (max(abs(y0[m]), abs(y1[m])) + 1.0) * w
                s5 += (e5[m] / sc) ** 2
                s3 += (e3[m] / sc) ** 2
            return 0.0 if s5 == 0.0 else h * s5 / sqrt((s5 + 0.01 * s3) * len(y0))

        kinks = self._kinks

        def kink(y0, f0, y1, f1, h):
            """
            (Step ending just past the first ICR crossing of the boundary in h, its edge), or None.

            The wrench is only C¹ where the ICR crosses an edge (its second derivative is
            log-singular), which an 8th-order step straddles at a loss; the crossing of edge
            k is a zero of the linear G_k = n_k · d, found by the cubic Hermite root on the
            step's end values and slopes.
            """
            first = best = None
            for n1, n2, n3, ax, ay, tx, ty, ln in kinks:
                g0 = n1 * y0[0] + n2 * y0[1] + n3 * y0[2]
                g1 = n1 * y1[0] + n2 * y1[1] + n3 * y1[2]
                if (g0 > 0.0) == (g1 > 0.0) or g0 == 0.0:
                    continue
                s0, s1 = h * (n1 * f0[0] + n2 * f0[1] + n3 * f0[2]), \
                    h * (n1 * f1[0] + n2 * f1[1] + n3 * f1[2])
                lo, hi = 0.0, 1.0
                u = g0 / (g0 - g1)
                for _ in range(30):     # safeguarded Newton on the Hermite cubic
                    v = 1.0 - u
                    gu = (g0 * (1 + 2 * u) * v * v + s0 * u * v * v + g1 * u * u * (3 - 2 * u)
                          - s1 * u * u * v)
                    if (gu > 0.0) == (g0 > 0.0):
                        lo = u
                    else:
                        hi = u
                    du = (6 * u * v * (g1 - g0) + s0 * v * (1 - 3 * u)
                          + s1 * u * (3 * u - 2))
                    un = u - gu / du if du != 0.0 else 0.5 * (lo + hi)
                    if not lo < un < hi:
                        un = 0.5 * (lo + hi)
                    if abs(un - u) < 1e-13:
                        break
                    u = un
                if first is not None and u >= first:
                    continue
                normal = (n1, n2, n3, g1 > 0.0)
                # Only a crossing of the edge segment itself is a kink (the line elsewhere is
                # not): the ICR c = ρ (−d2, d1) / d3 at the crossing, projected on the edge.
                dm = [y0[m] + u * (y1[m] - y0[m]) for m in range(3)]
                if dm[2] == 0.0:
                    continue
                cx, cy = -rho * dm[1] / dm[2], rho * dm[0] / dm[2]
                along = (cx - ax) * tx + (cy - ay) * ty
                if 0.0 <= along <= ln:
                    first, best = u, normal
            # A crossing in the first or last 1e-4 of a step straddles the kink by too
            # little to matter.
            if first is None or not 1e-4 < first < 1.0 - 1e-4:
                return None
            return first * h * (1.0 + 1e-6), best

        y = list(d) + [0.0, 0.0, 0.0, 0.0]
        sg = 0.0
        f = rhs(sg, y)
        steps = 0
        h = 0.05
        if record is not None:
            rec = ('slip', lam0, eps0, [sg], [list(y)], [list(f)])
            record.append(rec)
        stuck_idx = -1
        mode = None                 # None: σ; else (point, +1 grow / −1 approach, η target)
        if pts and ignore >= 0 and slip(y, f, ignore)[0] < _GROW_TO:
            mode = (ignore, 1.0, log(_GROW_TO))
        skip = ignore
        h_eta = 1.0
        while sg < _SIGMA_END:
            if mode is not None:
                i, sgn, target = mode
                fun = eta_rhs(i, sgn)
                z = y + [sg]
                eta = sgn * log(slip(y, f, i)[0])
                try:
                    fz = fun(eta, z)
                except _EtaBreak:
                    mode, skip = None, -1     # the slip no longer grows: may stick again
                    continue
                done = False
                while True:
                    hh = min(h_eta, target - eta)
                    try:
                        z1, fz1, e5, e3 = step8(fun, eta, z, fz, hh)
                        err = error(z, z1, e5, e3, hh, z[7])
                        bad = crossed(z, z1, i) or z1[7] < z[7]
                    except _EtaBreak:
                        err, bad = math.inf, True
                    if (err <= 1.0 and not bad) or hh < 1e-6:
                        break
                    h_eta = hh * (0.5 if bad else max(0.2, 0.9 * err ** (-1.0 / 8.0)))
                if not (err <= 1.0 and not bad):
                    mode, skip = None, -1   # the slip is not monotonic here: back to σ
                    continue
                steps += 1
                h_eta = hh * (min(10.0, 0.9 * err ** (-1.0 / 8.0)) if err > 0.0 else 10.0)
                y, sg = z1[:7], z1[7]
                f = [v / fz1[7] for v in fz1[:7]]
                done = hh >= target - eta
                if record is not None:
                    rec[3].append(sg)
                    rec[4].append(list(y))
                    rec[5].append(list(f))
                if done:
                    mode = None
                    if sgn < 0.0:
                        stuck_idx = i
                        break
                    skip = -1
                continue
            # σ mode: cap the step before any point could stick; near a stick switch to η.
            hmax = math.inf
            for i in range(len(pts)):
                qn, rate = slip(y, f, i)
                # Stuck below _STICK, or below 100x the error the step control allows in the
                # direction there (else a loose tolerance chatters around the threshold), but
                # never at a slip a step can still resolve (late σ at a loose tolerance would
                # otherwise pin a point that slides at the speed of the whole body).
                stick = min(max(_STICK, 100.0 * tol * min(exp(2.0 * sg), 1e6)), _STICK_MAX)
                if i == skip:
                    if qn < 100.0 * stick:
                        continue
                    skip = -1
                if qn < stick:
                    stuck_idx = i
                    break
                if rate < 0.0:
                    # Far from a stick keep 10 % short of the linear prediction; near it aim
                    # at the predicted stick itself: the flow is analytic up to it, and the
                    # miss is second order in the slip, so q falls quadratically per step.
                    hmax = min(hmax, (0.97 if qn < _NEAR_STICK else 0.9) * qn / -rate)
            if stuck_idx >= 0:
                break
            h = min(h, hmax, _SIGMA_END - sg)
            h_full, edge, tries = None, None, 0
            while True:
                y1, f1, e5, e3 = step7(rhs, sg, y, f, h)
                if kinks and h_full is None:
                    # Before the error test: a step straddling a kink misjudges its error.
                    hit = kink(y, f, y1, f1, h)
                    if hit is not None:
                        h_full, (h, edge) = h, hit     # end the step just past the kink
                        continue
                err = error(y, y1, e5, e3, h, sg)
                bad = bool(pts) and crossed(y, y1, skip)
                if (err <= 1.0 and not bad) or h < 1e-13:
                    if edge is not None and tries < 4:
                        n1, n2, n3, side = edge
                        g = n1 * y1[0] + n2 * y1[1] + n3 * y1[2]
                        if (g > 0.0) != side:       # landed short of the kink: reach past it
                            slope = n1 * f1[0] + n2 * f1[1] + n3 * f1[2]
                            tries += 1
                            if slope != 0.0:
                                h += -g / slope + 1e-6 * h
                                continue
                    break
                h *= 0.5 if bad else max(0.2, 0.9 * err ** (-1.0 / 8.0))
                h_full, edge, tries = None, None, 0     # the shorter step may stop short
            steps += 1
            sg += h
            y, f = y1, f1
            if record is not None:
                rec[3].append(sg)
                rec[4].append(list(y))
                rec[5].append(list(f))
            rest = None if h_full is None else h_full - h
            h *= min(10.0, 0.9 * err ** (-1.0 / 8.0)) if err > 0.0 else 10.0
            if rest is not None:
                h = max(h, rest)            # after a kink, go on with the step cut short
        l0 = lam0 * lam0 / mg
        stuck = None
        if stuck_idx >= 0:
            # Close the last ≤ _STICK of slip velocity by one Euler step, then pin the point.
            xr, yr, _ = pts[stuck_idx]
            qn, rate = slip(y, f, stuck_idx)
            dsg = 0.0 if rate >= 0.0 else qn / -rate
            y = [y[m] + dsg * f[m] for m in range(7)]
            sg += dsg
            qx, qy = y[0] - y[2] * yr, y[1] + y[2] * xr
            dvec = [y[0] - qx, y[1] - qy, y[2]]
            n = math.sqrt(sum(v * v for v in dvec))
            stuck = (stuck_idx, [v / n for v in dvec], lam0 * math.exp(-sg))
            tail = 0.0
        else:
            tail = 1.0
        # Analytic tail: ∫_{σe}^∞ e^{−2σ} dσ = e^{−2σe}/2 (direction frozen), ∫ e^{−σ} = e^{−σe}.
        n = math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2)
        d1, d2, d3 = y[0] / n, y[1] / n, y[2] / n
        psi = accel(d1, d2, d3)[3]
        e2 = tail * 0.5 * math.exp(-2.0 * sg) / psi
        th = eps0 * y[5]
        c, s = math.cos(th), math.sin(th)
        xs = y[3] + e2 * (c * d1 - s * d2)
        ys = y[4] + e2 * (s * d1 + c * d2)
        ths = y[5] + e2 * d3
        ts = y[6] + tail * math.exp(-sg) / psi
        if record is not None and tail:
            rec[3].append(math.inf)
            rec[4].append([d1, d2, d3, xs, ys, ths, ts])
            rec[5].append([0.0] * 7)
        return xs * l0, ys * l0, ths * eps0, ts * lam0 / mg, stuck, steps

    def _pivot_geometry(self, i, s):
        """α̂ [1/m] (ω̇ = −sign(ω) μ g α̂) and S0 of the static force per unit μMg at point i."""
        rp = self.points[i]
        others = [j for j in range(len(self.points)) if j != i]
        dvec = self.points[others] - rp
        dist = np.hypot(dvec[:, 0], dvec[:, 1])
        w = self.weights[others]
        alpha = float(np.sum(w * dist)) / (self.rho ** 2 + float(rp @ rp))
        zr = np.array([-rp[1], rp[0]])
        zd = np.stack([-dvec[:, 1], dvec[:, 0]], axis=1) / dist[:, None]
        s0 = s * alpha * zr + s * np.sum(w[:, None] * zd, axis=0)
        return alpha, s0, rp

    def _pivot_phase(self, i, d, lam, record, tol=_TOL, hold=False):
        """
        Exact rotation about the stuck point i; re-slip when its static force saturates.

        Returns (x, y, θ, t, twist) in the frame of the phase start; twist is None when the
        object comes to rest pivoting, else the body twist at re-slip (nudged to slip).

        Marginal sticks.  With x = ω²/μg the static force per unit μMg is S(x) = S0 + x r_p
        (module docstring).  If at entry |S| exceeds the friction μ w_p M g by a relative
        excess e0 while |S| falls with ω (d|S|²/dx > 0, always for the barbell), the point
        slips only until ω has fallen by ∝ e0, at a slip speed ∝ e0², then sticks for good:
        pinning it at once moves the twist by O(e0²) and the rest pose by O(e0³) of the slide
        scale.  So for e0 ≤ √tol (the integrator tolerance) or ``hold`` (the slip phase could
        not make the slip grow at all) the point is held; slipping through instead would
        hand the slip phase a slip below its own stick threshold, which re-sticks it at
        once: a cycle with no progress (issue 15).
        """
        mg = self.mu_g
        omega = lam * d[2] / self.rho
        s = 1.0 if omega > 0.0 else -1.0
        alpha, s0, rp = self._pivot_geometry(i, s)
        wp = float(self.weights[i])
        xe = omega * omega / mg

        def force(xv):
            return s0 + xv * rp
        x_end, twist = 0.0, None
        falling = float(s0 @ rp) + xe * float(rp @ rp) > 0.0
        margin = 1e-12
        if falling:
            margin = math.inf if hold else max(margin, math.sqrt(tol))
        if np.hypot(*force(xe)) > wp * (1.0 + margin):
            x_end = xe           # cannot stick: slip through at once
        elif np.hypot(*s0) > wp:
            a2, b2 = float(rp @ rp), float(s0 @ rp)
            c2 = float(s0 @ s0) - wp * wp
            disc = max(b2 * b2 - a2 * c2, 0.0)
            x_end = (-b2 - math.sqrt(disc)) / a2
            x_end = min(max(x_end, 0.0), xe)
        dth = s * (xe - x_end) / (2.0 * alpha)
        dt = (abs(omega) - math.sqrt(x_end * mg)) / (mg * alpha)
        # CoM turns by Δθ about the pinned point r_p (phase-start frame: pose at the origin).
        c, sn = math.cos(dth), math.sin(dth)
        px, py = rp
        xf = px + c * (-px) - sn * (-py)
        yf = py + sn * (-px) + c * (-py)
        if record is not None:
            record.append(('pivot', i, omega, alpha, x_end, dth, dt))
        if x_end > 0.0:
            om = s * math.sqrt(x_end * mg)
            udir = self._reslip_direction(i, om)
            lam2 = math.sqrt((om * rp[1]) ** 2 + (om * rp[0]) ** 2 + (self.rho * om) ** 2)
            # Body twist pivoting about r_p, plus a slip of the point in its consistent direction.
            # The nudge is at least 10x what the step control resolves (a loose tolerance
            # cannot follow a slip below its own error; the nudge costs O(nudge) in the pose).
            nudge = max(_NUDGE, 10.0 * tol)
            vx = om * rp[1] + nudge * lam2 * udir[0]
            vy = -om * rp[0] + nudge * lam2 * udir[1]
            twist = (vx, vy, om)
        return xf, yf, dth, dt, twist

    def _reslip_direction(self, i, om):
        """
        Direction û in which the pinned point i starts to slip when its static force saturates.

        With the point at rest, its slip acceleration is du/dt = b − c K û (body frame), where
        b = F_o/M − ω² r_p + (τ_o/I) ẑ × r_p holds the kinetic friction (F_o, τ_o) of the other
        points and the centripetal term, c = μ w_p M g and K the contact inverse-inertia matrix
        of r_p.  Friction opposes the slip, so a consistent start has du/dt = k û with k > 0:
        û = (k 𝟙 + c K)⁻¹ b, |û| = 1 (one root in k, as |(k 𝟙 + c K)⁻¹ b| falls from |S|/c > 1
        to 0).  Starting along that û keeps the slip direction smooth from the first step (any
        other start turns it on the time scale |u|/k, which costs hundreds of tiny steps).
        """
        mug = self.mu_g
        rp = self.points[i]
        fo = np.zeros(2)
        to = 0.0
        sg = 1.0 if om > 0.0 else -1.0
        for j, (r, w) in enumerate(zip(self.points, self.weights)):
            if j == i:
                continue
            d = r - rp
            u = sg * np.array([-d[1], d[0]]) / math.hypot(*d)
            fo -= mug * w * u
            to -= mug * w * (r[0] * u[1] - r[1] * u[0])
        zr = np.array([-rp[1], rp[0]])
        b = fo - om * om * rp + (to / self.rho ** 2) * zr
        ck = mug * float(self.weights[i]) * (np.eye(2) + np.outer(zr, zr) / self.rho ** 2)
        nb = math.hypot(*b)
        if nb == 0.0:
            return np.array([1.0, 0.0])

        def excess(k):
            return math.hypot(*np.linalg.solve(k * np.eye(2) + ck, b)) - 1.0
        lo, hi = 0.0, nb
        if excess(lo) <= 0.0:
            return b / nb
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if excess(mid) > 0.0:
                lo = mid
            else:
                hi = mid
        u = np.linalg.solve(hi * np.eye(2) + ck, b)
        return u / math.hypot(*u)

    # -- trajectory ---------------------------------------------------------------------------
    def trajectory(self, vx, vy, omega, n=200):
        """
        Sample the slide from strike to rest: dict of arrays, body frame of the start pose.

        Keys ``t`` [s], ``x``, ``y`` [m] (centre of mass), ``theta`` [rad], ``vx``, ``vy``
        [m/s] (CoM velocity, start frame) and ``omega`` [rad/s]; ``n`` samples uniform in time,
        the last one exactly the rest pose of :meth:`slide`.
        """
        vx, vy, omega = self._twist(vx, vy, omega)
        n = int(n)
        if n < 2:
            raise ValueError(f'n must be ≥ 2; got {n}')
        record = []
        rest = self._slide(vx, vy, omega, record)
        dense = self._dense(record)
        t_all = dense[0]
        t = np.linspace(0.0, rest.duration, n)
        out = {'t': t}
        for k, key in enumerate(('x', 'y', 'theta', 'vx', 'vy', 'omega'), start=1):
            out[key] = np.interp(t, t_all, dense[k])
        out['x'][-1], out['y'][-1], out['theta'][-1] = rest.x, rest.y, rest.theta
        out['vx'][-1] = out['vy'][-1] = out['omega'][-1] = 0.0
        return out

    def _dense(self, record, sub=12):
        """Dense samples (t, x, y, θ, vx, vy, ω) of a recorded slide (start frame)."""
        mg, rho = self.mu_g, self.rho
        cols = [[] for _ in range(7)]
        x0 = y0 = th0 = t0 = 0.0

        def emit(t, x, y, th, vx, vy, om):
            for col, val in zip(cols, (t, x, y, th, vx, vy, om)):
                col.append(val)
        for item in record:
            c0, s0 = math.cos(th0), math.sin(th0)
            if item[0] == 'translate':
                _, vx, vy, dur = item
                for tau in np.linspace(0.0, 1.0, 64):
                    f = tau - 0.5 * tau * tau
                    emit(t0 + tau * dur, x0 + f * dur * vx, y0 + f * dur * vy, th0,
                         (1 - tau) * vx, (1 - tau) * vy, 0.0)
                continue
            if item[0] == 'pivot':
                _, i, om, alpha, x_end, dth, dt = item
                px, py = self.points[i]
                wx, wy = x0 + c0 * px - s0 * py, y0 + s0 * px + c0 * py   # pinned point
                for tau in np.linspace(0.0, 1.0, 64):
                    tt = tau * dt
                    sgn = 1.0 if om > 0 else -1.0
                    w = om - sgn * mg * alpha * tt
                    a = om * tt - 0.5 * sgn * mg * alpha * tt * tt
                    c, s = math.cos(a), math.sin(a)
                    rx, ry = x0 - wx, y0 - wy
                    cx, cy = wx + c * rx - s * ry, wy + s * rx + c * ry
                    # Velocity of C: ω ẑ × (C − pivot).
                    emit(t0 + tt, cx, cy, th0 + a, -w * (cy - wy), w * (cx - wx), w)
                c, s = math.cos(dth), math.sin(dth)
                rx, ry = x0 - wx, y0 - wy
                x0, y0 = wx + c * rx - s * ry, wy + s * rx + c * ry
                th0 += dth
                t0 += dt
                continue
            _, lam0, eps0, sgs, ys, fs = item
            l0, tsc = lam0 * lam0 / mg, lam0 / mg
            for k in range(len(sgs) - 1):
                sa, sb = sgs[k], sgs[k + 1]
                ya, yb = np.array(ys[k]), np.array(ys[k + 1])
                if math.isinf(sb):
                    taus, pts_ = [1.0], [yb]
                else:
                    hh = sb - sa
                    fa, fb = np.array(fs[k]), np.array(fs[k + 1])
                    taus = np.linspace(0.0, 1.0, sub, endpoint=False)
                    pts_ = []
                    for u in taus:  # cubic Hermite in σ between accepted steps
                        h00, h10 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u
                        h01, h11 = -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2
                        pts_.append(h00 * ya + h10 * hh * fa + h01 * yb + h11 * hh * fb)
                for u, yy in zip(taus, pts_):
                    sg = math.inf if math.isinf(sb) else sa + u * (sb - sa)
                    lam = 0.0 if math.isinf(sg) else lam0 * math.exp(-sg)
                    d = yy[:3] / np.linalg.norm(yy[:3])
                    th = eps0 * yy[5]
                    vbx, vby = lam * d[0], lam * d[1]
                    thw = th0 + th
                    lx, ly = l0 * yy[3], l0 * yy[4]
                    emit(t0 + tsc * yy[6], x0 + c0 * lx - s0 * ly, y0 + s0 * lx + c0 * ly, thw,
                         math.cos(thw) * vbx - math.sin(thw) * vby,
                         math.sin(thw) * vbx + math.cos(thw) * vby, lam * d[2] / rho)
            yl = ys[-1]
            lx, ly = l0 * yl[3], l0 * yl[4]
            x0, y0 = x0 + c0 * lx - s0 * ly, y0 + s0 * lx + c0 * ly
            th0 += eps0 * yl[5]
            t0 += tsc * yl[6]
        arr = [np.array(col) for col in cols]
        order = np.argsort(arr[0], kind='stable')
        return [a[order] for a in arr]

    def lateral_friction(self, vx, vy, omega, n=400) -> LateralFriction:
        """
        Quantify the sideways friction of a slide (start body frame; for figures, §5.1).

        Along the slide, the ratio |F⊥|/|F| of the friction component perpendicular to the
        CoM velocity; at rest, the lateral drift from the initial velocity line, beside the
        straight prediction of the equivalent symmetric disc.
        """
        tr = self.trajectory(vx, vy, omega, n)
        th = tr['theta']
        c, s = np.cos(th), np.sin(th)
        vbx = c * tr['vx'] + s * tr['vy']           # CoM velocity in the current body frame
        vby = -s * tr['vx'] + c * tr['vy']
        fx, fy, _ = self.wrench(vbx, vby, tr['omega'])
        fn = np.hypot(fx, fy)
        vn = np.hypot(vbx, vby)
        ok = (fn > 0) & (vn > 1e-9 * max(float(vn.max()), 1e-300))
        ratio = np.zeros_like(fn)
        ratio[ok] = np.abs(fx[ok] * vby[ok] - fy[ok] * vbx[ok]) / (fn[ok] * vn[ok])
        v0 = math.hypot(vx, vy)
        ux, uy = (vx / v0, vy / v0) if v0 > 0 else (1.0, 0.0)
        xf, yf = tr['x'][-1], tr['y'][-1]
        try:
            sym = self.equivalent_disc().slide(v0, omega)
        except Exception:   # noqa: B902 - the comparison is optional
            sym = (math.nan, math.nan)
        dt = np.diff(tr['t'])
        mean = float(np.sum(0.5 * (ratio[1:] + ratio[:-1]) * dt) / max(tr['t'][-1], 1e-300))
        return LateralFriction(float(ratio.max()), mean, ux * yf - uy * xf, ux * xf + uy * yf,
                               float(th[-1]), tuple(sym), tr['t'], ratio)

    # -- inverse ------------------------------------------------------------------------------
    def equivalent_disc(self):
        """
        Return the symmetric disc with this mass, inertia, friction and mean support radius.

        Disc support of radius R = 1.5 r̄ (so ∫|r| dm matches: same pure spin, eq. 28; pure
        slides agree for every object).  Built lazily (a table of ~0.3 s, cached per κ).
        """
        if self._disc is None:
            from ..symmetric.sliding import SlidingObject
            self._disc = SlidingObject(self.mass, 1.5 * self.mean_support_radius,
                                       support='disc', inertia=self.inertia,
                                       friction=self.friction, gravity=self.gravity)
        return self._disc

    def _guess(self, dist, heading, alpha):
        try:
            v0, w0 = self.equivalent_disc().solve_inverse(dist, alpha)
        except Exception:   # noqa: B902 - fall back to the uncoupled closed forms
            v0 = math.sqrt(2.0 * self.mu_g * dist)
            w0 = math.copysign(math.sqrt(2.0 * self.mu_g * self.mass * self.mean_support_radius
                                         * abs(alpha) / self.inertia), alpha)
        return [v0 * math.cos(heading), v0 * math.sin(heading), self.rho * w0]

    def _residual(self, u, goal, tol=_TOL):
        # Python floats: np.float64 arithmetic would make the unrolled integrator ~3x slower.
        r = self._slide(float(u[0]), float(u[1]), float(u[2]) / self.rho, None, tol)
        return [r.x - goal[0], r.y - goal[1], self.rho * (r.theta - goal[2])]

    def _newton(self, u, goal, scale, bound=math.inf, max_iter=40):
        """
        Damped Newton with Broyden updates in the scaled unknowns u = (vx, vy, ρω).

        The stages of ``_LADDER`` share one Jacobian (the equivalent disc's first, finite
        differences on loose slides when it fails to descend): each slides at its tolerance
        until the residual is within its target times the goal ``scale`` [m] or stops falling
        (its noise floor); the last, accurate one then takes one or two iterations.
        An iterate whose energy is clearly above ``bound`` (another branch's) is given up.
        Returns (u, |residual|), the residual infinite when given up.
        """
        jac, tried_disc = None, False
        for slide_tol, target in _LADDER:
            target *= scale
            r = self._residual(u, goal, slide_tol)
            nr = math.sqrt(sum(v * v for v in r))
            for _ in range(max_iter):
                # The energy is known to about the relative residual (distance ∝ speed²):
                # give up once even 3x that margin cannot bring it under the bound.
                if self._energy(u) > bound * (1.0 + 3.0 * nr / scale + 1e-6):
                    return u, math.inf
                if nr <= target:
                    break
                if jac is None and not tried_disc:
                    jac, fresh, tried_disc = self._disc_jacobian(u), False, True
                elif jac is None:
                    # Forward differences on loose slides: 1e-4 relative Jacobian error.
                    jac = np.empty((3, 3))
                    jac_tol = max(slide_tol, _LOOSE)
                    base = r if slide_tol == jac_tol else self._residual(u, goal, jac_tol)
                    for k in range(3):
                        hk = 1e-4 * max(math.sqrt(sum(v * v for v in u)), 1e-6)
                        up = list(u)
                        up[k] += hk
                        jac[:, k] = (np.array(self._residual(up, goal, jac_tol)) -
                                     np.array(base)) / hk
                    fresh = True
                elif jac is not None:
                    fresh = False
                try:
                    step = -np.linalg.solve(jac, r)
                except np.linalg.LinAlgError:
                    break
                lam = 1.0
                for _ in range(12):
                    un = [u[k] + lam * step[k] for k in range(3)]
                    rn = self._residual(un, goal, slide_tol)
                    nn = math.sqrt(sum(v * v for v in rn))
                    if nn < nr:
                        break
                    lam *= 0.5
                else:
                    if fresh:
                        break       # no descent even along a fresh Newton step: noise floor
                    jac = None
                    continue
                dx = np.array(un) - u
                df = np.array(rn) - r
                jac = jac + np.outer(df - jac @ dx, dx) / float(dx @ dx)
                u, r, nr = un, rn, nn
        return u, nr

    def _disc_jacobian(self, u):
        """
        Jacobian of the equivalent disc's slide map at u = (vx, vy, ρω) (costs no slide).

        The disc goes straight along v, its distance D and rotation A from the symmetric
        table: (x, y, ρθ) = (D cos h, D sin h, ρ A), h the heading of v.  Central
        differences on it; the first Newton steps try it before any finite-difference slide.
        """
        disc = self.equivalent_disc()
        jac = np.empty((3, 3))
        hk = 1e-6 * max(math.sqrt(sum(v * v for v in u)), 1e-9)

        def fmap(w):
            v = math.hypot(w[0], w[1])
            dist, rot = disc.slide(v, w[2] / self.rho)
            c, s = (w[0] / v, w[1] / v) if v > 0.0 else (1.0, 0.0)
            return np.array([dist * c, dist * s, self.rho * rot])
        for k in range(3):
            up, um = list(u), list(u)
            up[k] += hk
            um[k] -= hk
            jac[:, k] = (fmap(up) - fmap(um)) / (2.0 * hk)
        return jac

    def _solve_branch(self, gx, gy, alpha, bound=math.inf):
        dist, heading = math.hypot(gx, gy), math.atan2(gy, gx)
        scale = max(dist, self.rho * abs(alpha))
        tol = 2e-11 * scale         # a few times the slide's own accuracy
        goal = (gx, gy, alpha)
        u, nr = self._newton(self._guess(dist, heading, alpha), goal, scale, bound)
        if math.isinf(nr):
            return None             # dearer than the branch already solved
        if nr > tol:
            # Continuation in the size of the goal from where the disc guess is good.
            u = None
            fracs = (0.05, 0.15, 0.3, 0.5, 0.75, 1.0)
            prev = None
            for f in fracs:
                g = (f * gx, f * gy, f * alpha)
                start = self._guess(f * dist, heading, f * alpha) if u is None else \
                    [v * math.sqrt(f / prev) for v in u]
                u, nr = self._newton(start, g, f * scale)
                if nr > 1e-9 * f * scale:
                    return None
                prev = f
        return [float(u[0]), float(u[1]), float(u[2]) / self.rho]

    def solve_inverse(self, x, y, theta, branches=True):
        """
        Least-energy body twist (vx, vy [m/s], ω [rad/s]) that slides the object to (x, y, θ).

        Goal in the body frame of the start pose [m, rad].  With ``branches`` the rotation is
        taken modulo 2π and the branches θ + 2πk that can be cheapest (the nearest turn each
        way) are solved, keeping the least kinetic energy M|v|²/2 + Iω²/2; otherwise θ is the
        literal rotation.  Raises ValueError when no twist reaches the goal.
        """
        gx, gy, gth = check_real('x', x), check_real('y', y), check_real('theta', theta)
        base = _wrap(gth) if branches else gth
        if gx == 0.0 and gy == 0.0 and base == 0.0:
            return 0.0, 0.0, 0.0
        if base == 0.0:
            # Pure translation: straight, eq. 27 (any other branch turns a full 2π more).
            d = math.hypot(gx, gy)
            v0 = math.sqrt(2.0 * self.mu_g * d)
            return v0 * gx / d, v0 * gy / d, 0.0
        alphas = [base]
        if branches:
            other = base - math.copysign(_TWO_PI, base)
            # The far turn only when the equivalent disc says it may be cheaper (20 % margin
            # for the asymmetry), and the one it rates cheaper first: the other is polished
            # only if it still undercuts it after the loose Newton stage.
            e_near = self._energy(self._guess(math.hypot(gx, gy), 0.0, base))
            e_far = self._energy(self._guess(math.hypot(gx, gy), 0.0, other))
            if e_far < 1.2 * e_near:
                alphas = [base, other] if e_near <= e_far else [other, base]
        best = None
        for a in alphas:
            sol = self._solve_branch(gx, gy, a, math.inf if best is None else best[0])
            if sol is None:
                continue
            e = self._energy([sol[0], sol[1], self.rho * sol[2]])
            if best is None or e < best[0]:
                best = (e, sol)
        if best is None:
            raise ValueError(f'no initial twist slides the object to the goal '
                             f'(x={gx:.6g} m, y={gy:.6g} m, theta={gth:.6g} rad): the Newton '
                             f'iteration and its continuation failed on every rotation branch')
        return tuple(best[1])

    def _energy(self, u):
        """Kinetic energy [J] M|v|²/2 + Iω²/2 of the scaled unknowns u = (vx, vy, ρω)."""
        return 0.5 * self.mass * (u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
