"""
Non-symmetric planar objects (barbells, polygons; the open problem of paper §5.1): the front.

Frames and units: SI, radians.  The body frame (REP-103: x forward, y left, yaw CCW) has its
origin at the centre of mass C; ``slide`` takes the twist (vx, vy, ω) just after the strike in
the body frame of the start pose and returns the rest pose (x, y, θ) of C in that same frame.

:class:`PlanarObject` is a thin :class:`Body` over the package's parts: :mod:`.support` (the
support kinds and their geometry), :mod:`.slide` (the forward slide on the DOP853 step of
:mod:`.dop853`; its docstring has the equations of motion), :mod:`.inverse` (the least-energy
twist to a pose), :mod:`.lateral` (sideways friction) and :mod:`.impact` (the Routh impact).
"""
from __future__ import annotations

import math

import numpy as np

from . import inverse, slide as slider
from .friction import polygon_polar_moment
from .impact import planar_impact_at, strike_for_twist
from .lateral import lateral_friction, LateralFriction
from .slide import PlanarSlide
from .support import PointSupport, PolygonSupport, Support
from .. import validate as check
from ..body import Body, Motion, StrikeOutcome, Trajectory
from ..geometry import Pose2D, rotate
from ..striker import ImpactResult
from ..symmetric.slide_table import GUESS_GRID
from ..symmetric.sliding import KAPPA_RANGE, SlidingObject

__all__ = ['PlanarObject', 'PlanarSlide', 'LateralFriction']


class PlanarObject(Body):
    """
    A rigid planar object sliding on a table with Coulomb friction μ (paper §5.1): a :class:`Body`.

    Build with :meth:`barbell` or :meth:`polygon`, or from any :class:`.support.Support`.
    Attributes (SI): ``mass`` [kg], ``inertia`` [kg m²] about the centre of mass, ``friction``
    μ, ``gravity`` [m/s²], ``mu_g`` μ g [m/s²], ``radius`` [m] (largest distance of the
    boundary from the centre of mass), ``rho`` [m] (radius of gyration √(I/M)),
    ``mean_support_radius`` [m], ``support`` (its geometry), ``dynamics`` (what the slide
    integrator uses, :meth:`.support.Support.dynamics`), ``kind`` (a descriptive name:
    'barbell', 'polygon', …), the support's ``points``, ``weights``, ``end_radius``,
    ``vertices`` and ``area`` (None where they do not apply) and ``strike_tables``, the
    planner's cache {striker μ_s: :class:`.chain.StrikeTable`} (:func:`.chain.strike_table`),
    built on the surface μ ``strike_surface`` (this object's, and its copies' too),
    ``recent_slides``, its last few slides (:class:`.slide.RecentSlides`, one per copy), and
    ``recent_roots``, its last few inverse slides (:class:`.inverse.RecentRoots`).
    ``support``, ``dynamics``, ``strike_tables``, ``strike_surface`` and ``recent_roots`` are
    shared by :meth:`with_friction` copies.
    Body frame REP-103 with the origin at the centre of mass.
    """

    def __init__(self, support: Support, mass, inertia, friction=0.25, gravity=9.81):
        if not isinstance(support, Support):
            raise TypeError(f'support must be a Support; got {type(support).__name__}')
        self.mass = check.positive('mass', mass)
        self.inertia = check.positive('inertia', inertia)
        self.friction = check.positive('friction', friction)
        self.gravity = check.positive('gravity', gravity)
        self.rho = math.sqrt(self.inertia / self.mass)
        kappa = (support.radius / self.rho) * (support.radius / self.rho)   # ** can raise
        if not kappa >= KAPPA_RANGE[0]:
            # All the mass within R gives ρ ≤ R; far beyond, the body turns too little for its
            # slide's steps (a 12 x 4 cm box of 10 kg m² gave up after 1e5 of them).
            raise ValueError(f'inertia {self.inertia:g} kg m² gives a radius of gyration '
                             f'{self.rho:.3g} m, more than {KAPPA_RANGE[0] ** -0.5:.3g} × the '
                             f"object's radius {support.radius:.3g} m (κ = M R²/I = "
                             f'{kappa:.3g} < {KAPPA_RANGE[0]:g})')
        self.mu_g = self.friction * self.gravity
        self.support = support
        self.dynamics = support.dynamics(self.rho)
        self.strike_tables = {}
        self.strike_surface = self.friction
        self.recent_slides = slider.RecentSlides()
        self.recent_roots = inverse.RecentRoots()
        self._disc = None

    # Geometry, read through to the support (one home for each).
    kind = property(lambda self: self.support.kind, doc='Descriptive name of the support kind.')
    points = property(lambda self: self.support.points, doc='(n, 2) support points [m] or None.')
    weights = property(lambda self: self.support.weights, doc='(n,) load fractions or None.')
    end_radius = property(lambda self: self.support.end_radius, doc='End-disc radius [m].')
    vertices = property(lambda self: self.support.vertices, doc='(n, 2) CCW vertices [m].')
    area = property(lambda self: self.support.area, doc='Polygon area [m²] or None.')
    radius = property(lambda self: self.support.radius, doc='Bounding radius [m].')
    mean_support_radius = property(lambda self: self.support.mean_support_radius,
                                   doc='Load-weighted mean distance of the support from C [m].')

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
        mass = check.positive('mass', mass)
        length = check.positive('length', length)
        q = check.real('mass_ratio', mass_ratio)
        if not 0.0 < q < 1.0:
            raise ValueError(f'mass_ratio must be in (0, 1); got {mass_ratio!r}')
        end_radius = check.positive('end_radius', end_radius)
        if end_radius >= 0.5 * length:
            raise ValueError(f'end_radius must be < length/2 = {0.5 * length} m so the end discs '
                             f'do not overlap; got {end_radius!r}')
        support = PointSupport([(-q * length, 0.0), ((1.0 - q) * length, 0.0)], [1.0 - q, q],
                               end_radius, kind='barbell')
        obj = cls(support, mass, mass * q * (1.0 - q) * length * length, friction, gravity)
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
        support = PolygonSupport.from_vertices(vertices)
        mass = check.positive('mass', mass)
        if inertia is None:
            inertia = mass * polygon_polar_moment(support.vertices) / support.area
        else:
            inertia = check.positive('inertia', inertia)
        return cls(support, mass, inertia, friction, gravity)

    def with_friction(self, friction):
        """
        Return the same object on a surface of another μ.

        Shares the support, its dynamics (with the far-field wrench table, per unit μMg so
        independent of μ), the strike tables (which serve any μ,
        :meth:`.chain.StrikeTable.speed_factor`) and the equivalent disc's symmetric table:
        all are built once, not in every copy.  The remembered inverse slides are shared too:
        each records its μ, and serves any other exactly (scaled as the strike tables are).
        """
        friction = check.positive('friction', friction)
        clone = object.__new__(PlanarObject)
        clone.__dict__.update(self.__dict__)
        clone.friction = friction
        clone.mu_g = friction * clone.gravity
        clone.recent_slides = slider.RecentSlides()
        try:
            clone._disc = self.equivalent_disc().with_friction(friction)
        except ValueError:          # no disc for this shape: the inverse falls back without
            clone._disc = None
        return clone

    def fresh_copy(self):
        """Return a copy sharing the tables and no remembered slides or roots (:class:`Body`)."""
        clone = self.with_friction(self.friction)
        clone.recent_roots = inverse.RecentRoots()
        return clone

    def __repr__(self):
        return (f'PlanarObject.{self.kind}(mass={self.mass}, inertia={self.inertia:.6g}, '
                f'friction={self.friction}, gravity={self.gravity}, radius={self.radius:.6g})')

    # -- geometry ---------------------------------------------------------------------------
    def outline(self, n=32):
        """Return a closed list of body-frame boundary points [m] (``n`` a circle) for drawing."""
        return self.support.outline(n)

    def boundary_point(self, pose, contact, tolerance):
        """
        Nearest boundary point to a world contact point and its inward normal, or None.

        ``pose``: world pose (x [m], y [m], θ [rad]) of the object (a :class:`Pose2D` or a
        3-sequence); ``contact``: world point (x, y) [m].  Returns ((x, y) [m], normal yaw
        [rad]) in the world frame, None when the contact is more than ``tolerance`` [m] off
        the boundary.  The normal is an edge's inward normal (the bisector of the two edge
        normals at a vertex) or, for a barbell, the direction to the centre of the nearest
        end disc.  Where a real striker meets an object whose pose it knows only to the
        tracker's accuracy.
        """
        px, py, th = (pose.x, pose.y, pose.theta) if hasattr(pose, 'theta') else pose
        px, py, th = check.real('pose x', px), check.real('pose y', py), \
            check.real('pose theta', th)
        cx, cy = check.real('contact x', contact[0]), check.real('contact y', contact[1])
        tol = check.nonnegative('tolerance', tolerance)
        c, s = math.cos(th), math.sin(th)
        dx, dy = cx - px, cy - py
        found = self.support.nearest(c * dx + s * dy, -s * dx + c * dy)   # in the body frame
        if found is None or found[0] > tol:
            return None
        _, near, (nx, ny) = found
        point = (px + c * near[0] - s * near[1], py + s * near[0] + c * near[1])
        return point, math.atan2(s * nx + c * ny, c * nx - s * ny)

    # -- friction -----------------------------------------------------------------------------
    @property
    def table(self):
        """Far-field wrench table of a polygon (built lazily once; ``None`` for point supports)."""
        return self.dynamics.table

    def wrench(self, vx, vy, omega):
        """Friction force (Fx, Fy) [N] and torque τ [N m] for body twists (vectorised, exact)."""
        tw = np.stack(np.broadcast_arrays(np.asarray(vx, dtype=float), np.asarray(vy, dtype=float),
                                          np.asarray(omega, dtype=float)), axis=-1)
        w = self.support.wrench(tw)
        scale = self.friction * self.mass * self.gravity
        return scale * w[..., 0], scale * w[..., 1], scale * w[..., 2]

    def lateral_friction(self, vx, vy, omega, n=400) -> LateralFriction:
        """Quantify the sideways friction of a slide (:func:`.lateral.lateral_friction`)."""
        vx, vy, omega = self._twist(vx, vy, omega)
        return lateral_friction(self, vx, vy, omega, check.count('n', n, 2))

    # -- forward ------------------------------------------------------------------------------
    @staticmethod
    def _twist(vx, vy, omega):
        return check.real('vx', vx), check.real('vy', vy), check.real('omega', omega)

    def slide(self, vx, vy, omega):
        """
        Return the rest pose (x, y [m], θ [rad]) after a start with body twist (vx, vy, ω).

        The twist is in m/s and rad/s.  Frames: the body frame of the start pose, origin at
        the centre of mass.
        """
        r = self.slide_full(vx, vy, omega)
        return r.x, r.y, r.theta

    def slide_full(self, vx, vy, omega) -> PlanarSlide:
        """Rest pose, duration [s], final pivot and step count of a slide (see :meth:`slide`)."""
        return slider.slide(self, *self._twist(vx, vy, omega))

    def trajectory(self, vx, vy, omega, n=200) -> Trajectory:
        """
        Sample the slide from strike to rest, in the body frame of the start pose.

        A :class:`Trajectory` of ``n`` samples uniform in time: ``t`` [s], ``x``, ``y`` [m]
        (centre of mass), ``theta`` [rad], ``v`` [m/s] (speed of the centre of mass) and
        ``omega`` [rad/s]; the last sample is exactly the rest pose of :meth:`slide`.
        """
        vx, vy, omega = self._twist(vx, vy, omega)
        n = int(n)
        if n < 2:
            raise ValueError(f'n must be ≥ 2; got {n}')
        _, (t, x, y, theta, wx, wy, om) = slider.sample(self, vx, vy, omega, n)
        return Trajectory(t, x, theta, np.hypot(wx, wy), om, y=y, vx=wx, vy=wy)

    trajectory_twist = trajectory

    def motion(self, vx, vy, omega) -> Motion:
        """
        Return the slide as a function of time, on the integrator's own dense output.

        The samples are the ends and middles of every DOP853 step (and every phase's switch),
        so the :class:`Motion` interpolates within steps, never across a kink of the dynamics;
        it is within ~1e-7 m of the slide (finer samples do not do better: the order-3
        interpolant of a step is the limit).
        """
        record = []
        rest = slider.slide(self, *self._twist(vx, vy, omega), record)
        t, x, y, theta, wx, wy, om = slider.dense(self, record, sub=2)
        t, x, y, theta = (np.append(a, b) for a, b in ((t, rest.duration), (x, rest.x),
                                                       (y, rest.y), (theta, rest.theta)))
        wx, wy, om = (np.append(a, 0.0) for a in (wx, wy, om))
        return Motion(Trajectory(t, x, theta, np.hypot(wx, wy), om, y=y, vx=wx, vy=wy),
                      self.rho)

    def contact_shapes(self):
        """Return the support's contact geometry (end discs, or the polygon)."""
        return self.support.contact_shapes()

    def slide_twist(self, vx, vy, omega) -> PlanarSlide:
        """Return :meth:`slide_full` (the :class:`Body` interface)."""
        return self.slide_full(vx, vy, omega)

    def inverse_twist(self, x, y, theta):
        """Return :meth:`solve_inverse` for the literal rotation θ (:class:`Body` interface)."""
        return self.solve_inverse(x, y, theta, branches=False)

    def strike(self, striker, pose, contact, normal_yaw, velocity) -> StrikeOutcome:
        """Strike at rest at ``pose`` (world frame): its Routh impact, then its slide."""
        check.instance('pose', pose, Pose2D)
        vx, vy, omega, impulse, sticking = planar_impact_at(self, striker, pose, contact,
                                                            normal_yaw, velocity)
        r = self.slide_full(vx, vy, omega)
        hit = ImpactResult(rotate((vx, vy), pose.theta), omega, impulse, sticking)
        return StrikeOutcome(hit, (vx, vy, omega), pose.compose(Pose2D(r.x, r.y, r.theta)),
                             r.duration)

    def strike_for_twist(self, striker, pose, twist, check_speed=True):
        """Return the strike giving the body twist ``twist`` at ``pose`` (least striker speed)."""
        return strike_for_twist(self, striker, pose, *twist, check_speed=check_speed)

    # -- inverse ------------------------------------------------------------------------------
    def equivalent_disc(self):
        """
        Return the symmetric disc with this mass, inertia, friction and mean support radius.

        Disc support of radius R = 1.5 r̄ (so ∫|r| dm matches: same pure spin, eq. 28; pure
        slides agree for every object).  Built lazily, on a table that seeds the inverse
        (:data:`GUESS_GRID`, ~1e-7: the disc is a model of the object to some per cent; ~10 ms,
        cached per κ).
        """
        if self._disc is None:
            self._disc = SlidingObject(self.mass, 1.5 * self.mean_support_radius,
                                       support='disc', inertia=self.inertia,
                                       friction=self.friction, gravity=self.gravity,
                                       grid=GUESS_GRID)
        return self._disc

    def solve_inverse(self, x, y, theta, branches=True):
        """
        Least-energy body twist (vx, vy [m/s], ω [rad/s]) that slides the object to (x, y, θ).

        Goal in the body frame of the start pose [m, rad].  With ``branches`` the rotation is
        taken modulo 2π and the branches θ + 2πk that can be cheapest (the nearest turn each
        way) are solved, keeping the least kinetic energy M|v|²/2 + Iω²/2; otherwise θ is the
        literal rotation.  Raises ValueError when no twist reaches the goal
        (:func:`.inverse.solve_inverse`).
        """
        return inverse.solve_inverse(self, x, y, theta, branches)
