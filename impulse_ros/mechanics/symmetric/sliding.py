"""
The sliding-object API: forward, inverse and trajectories (paper §3).

The physics and its scaling are explained in :mod:`.slide_table`; this module
turns the dimensionless tables into metres, radians and seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import integrate

from .impact import cone_limit, impact, strike_for
from .slide_table import EXACT_GRID, HALF_PI, SlideTable
from .support import make_support, NARROWEST_ANNULUS, SupportDistribution
from .. import validate as check
from ..body import Body, Circle, Slide, StrikeOutcome, Trajectory
from ..geometry import Pose2D, rotate, TWO_PI

__all__ = ['KAPPA_RANGE', 'SlidingObject', 'SlideResult', 'Trajectory', 'integrate_slide']


#: Largest |α| R / d the inverse solves to its documented accuracy (1e-9 relative, checked
#: by test_hostile_mechanics): beyond it the velocity angle lies within ~1e-6 rad of pure spin
#: and cos β loses its digits (3e-10 relative at 1e7, 1e-7 at 1e9, 1e-6 at 1e10).
MAX_SPIN_RATIO = 1e6
#: Range of κ = M R²/I over which the tables are built and checked.
KAPPA_RANGE = (1e-3, 1e3)
_SUPPORTS = ('disc', 'ring', 'annulus', 'profile')


def mu_g_of(friction, gravity):
    """μ g [m/s²], refusing a product outside the normal float range."""
    return check.finite_result('friction', friction, '', friction * gravity, 'μ g')


@dataclass(frozen=True)
class SlideResult:
    """Outcome of one slide in the object's initial frame (paper Fig. 1)."""

    distance: float  #: x_f [m], along the initial velocity
    rotation: float  #: θ_f [rad], signed like ω0
    duration: float  #: t_f [s]


class SlidingObject(Body):
    """
    A rotationally symmetric object sliding on a plane with Coulomb friction: a :class:`Body`.

    Parameters (SI)
    ---------------
    mass : kg.  radius : m (rim radius R).
    support : 'disc' | 'ring' | 'annulus' | 'profile' or a SupportDistribution.
    inertia : kg m² about the centre; ``None`` means a uniform solid disc, M R²/2,
        independently of the support (a hockey puck is a solid cylinder on a ring).
    support_inner_radius : m, inner edge of an annulus support.
    support_profile : (radii [m], pressures) for ``support='profile'``.
    friction : surface Coulomb coefficient μ.  gravity : m/s².
    grid : the slide table's grid (:data:`.slide_table.EXACT_GRID`, or
        :data:`.slide_table.GUESS_GRID` for a model that only seeds an iteration).
    """

    def __init__(
        self,
        mass,
        radius,
        support='disc',
        inertia=None,
        support_inner_radius=0.0,
        friction=0.25,
        gravity=9.81,
        support_profile=None,
        grid=EXACT_GRID,
    ):
        self.mass = check.positive('mass', mass, 'kg')
        self.radius = check.positive('radius', radius, 'm')
        self.friction = check.positive('friction', friction)
        self.gravity = check.positive('gravity', gravity, 'm/s²')
        self.mu_g = mu_g_of(self.friction, self.gravity)
        if inertia is None:
            r2 = self.radius * self.radius      # not **2, which raises OverflowError
            inertia = check.finite_result('radius', self.radius, 'm', 0.5 * self.mass * r2,
                                          'the inertia M R²/2')
        self.inertia = check.positive('inertia', inertia, 'kg m²')
        kappa = check.finite_result(
            'inertia', self.inertia, 'kg m²', self.mass * self.radius * self.radius / self.inertia,
            'κ = M R²/I',
        )
        if not KAPPA_RANGE[0] * (1 - 1e-12) <= kappa <= KAPPA_RANGE[1] * (1 + 1e-12):
            raise ValueError(
                f'inertia {self.inertia:g} kg m² gives κ = M R²/I = {kappa:.3g}, outside the '
                f'range [{KAPPA_RANGE[0]:g}, {KAPPA_RANGE[1]:g}] the slide tables are built for'
            )
        if not isinstance(support, SupportDistribution):
            if not isinstance(support, str):
                raise TypeError(
                    f'support must be one of {_SUPPORTS} or a SupportDistribution; '
                    f'got {support!r}'
                )
            if support not in _SUPPORTS:
                raise ValueError(f'support must be one of {_SUPPORTS}; got {support!r}')
        inner = check.nonnegative('support_inner_radius', support_inner_radius, 'm')
        if support == 'annulus':
            thinnest = self.radius * (1.0 - NARROWEST_ANNULUS)
            if not inner <= thinnest:
                raise ValueError(
                    f'support_inner_radius must be in [0, (1 − {NARROWEST_ANNULUS:g}) × '
                    f"radius = {thinnest!r}] for an annulus (a thinner rim: support='ring'); "
                    f'got {inner!r}'
                )
        elif inner != 0.0:
            raise ValueError(
                f"support_inner_radius applies only to support='annulus'; got {inner!r} with "
                f'support={support!r}'
            )
        profile = None
        if support_profile is not None:
            if support != 'profile':
                raise ValueError(
                    f"support_profile applies only to support='profile'; got support={support!r}"
                )
            if isinstance(support_profile, (str, bytes)) or len(support_profile) != 2:
                raise TypeError(
                    'support_profile must be a pair (radii [m], pressures); '
                    f'got {support_profile!r}'
                )
            radii = check.real_array('support_profile radii', support_profile[0], unit='m')
            pressures = check.real_array('support_profile pressures', support_profile[1])
            profile = (radii / self.radius, pressures)
        elif support == 'profile':
            raise ValueError("support='profile' needs support_profile=(radii [m], pressures)")
        self.support = make_support(support, inner / self.radius, profile)
        self.kappa = kappa
        self.table = SlideTable.for_shape(self.support, self.kappa, grid)

    def __repr__(self):
        return (
            f'SlidingObject(mass={self.mass}, radius={self.radius}, support={self.support!r}, '
            f'inertia={self.inertia}, friction={self.friction}, gravity={self.gravity})'
        )

    def with_friction(self, friction):
        """Return the same object on a surface of another μ (sharing the table)."""
        clone = object.__new__(SlidingObject)
        clone.__dict__.update(self.__dict__)
        clone.friction = check.positive('friction', friction)
        clone.mu_g = mu_g_of(clone.friction, clone.gravity)
        return clone

    # -- forward -----------------------------------------------------------
    def velocity_angle(self, v0, omega0):
        """Velocity angle β and λ² = v0² + (R ω0)², refusing what would overflow or underflow."""
        v0 = check.nonnegative('v0', v0, 'm/s')
        omega0 = check.real('omega0', omega0, 'rad/s')
        w = self.radius * abs(omega0)
        lam2 = v0 * v0 + w * w
        name, value, unit = ('v0', v0, 'm/s') if v0 >= w else ('omega0', omega0, 'rad/s')
        check.finite_result(name, value, unit, lam2 / self.mu_g, 'the slide', zero_ok=True)
        if lam2 == 0.0 and (v0 != 0.0 or w != 0.0):
            raise ValueError(f'{name} {value:g} {unit} underflows the slide (λ² = 0)')
        return math.atan2(w, v0), lam2

    def slide_full(self, v0, omega0) -> SlideResult:
        """Rest distance [m], signed rotation [rad] and duration [s] for (v0 [m/s], ω0 [rad/s])."""
        beta, lam2 = self.velocity_angle(v0, omega0)
        if lam2 == 0.0:
            return SlideResult(0.0, 0.0, 0.0)
        sign = 1.0 if omega0 >= 0.0 else -1.0
        if omega0 == 0.0:  # pure slide, eq. 27
            return SlideResult(lam2 / (2.0 * self.mu_g), 0.0, math.sqrt(lam2) / self.mu_g)
        if v0 == 0.0:  # pure spin, eq. 28: A(π/2) = κ ρ̄
            k_rho = self.kappa * self.table.mean_radius
            rotation = sign * lam2 / (2.0 * k_rho * self.mu_g * self.radius)
            if not math.isfinite(rotation):
                raise ValueError(f'omega0 {omega0:g} rad/s overflows the slide (rotation)')
            return SlideResult(0.0, rotation, math.sqrt(lam2) / (k_rho * self.mu_g))
        xs, ts, tt = self.table.scalar(beta)
        rotation = sign * lam2 * ts / (self.mu_g * self.radius)
        if not math.isfinite(rotation):
            raise ValueError(f'omega0 {omega0:g} rad/s overflows the slide (rotation)')
        return SlideResult(lam2 * xs / self.mu_g, rotation, math.sqrt(lam2) * tt / self.mu_g)

    def slide(self, v0, omega0):
        """Rest (x_f [m] along the initial velocity, signed θ_f [rad]) for (v0 [m/s], ω0)."""
        r = self.slide_full(v0, omega0)
        return r.distance, r.rotation

    def slide_array(self, v0, omega0):
        """Vectorised :meth:`slide` over arrays (v0 ≥ 0): arrays x_f [m], θ_f [rad]."""
        v0 = check.real_array('v0', v0, low=0.0, unit='m/s')
        omega0 = check.real_array('omega0', omega0, unit='rad/s')
        try:
            v0, omega0 = np.broadcast_arrays(v0, omega0)
        except ValueError as exc:
            raise ValueError(f'v0 and omega0 must broadcast together: {exc}') from None
        w = self.radius * np.abs(omega0)
        with np.errstate(over='ignore'):
            lam2 = v0 * v0 + w * w
        if not np.all(np.isfinite(lam2 / self.mu_g)):
            raise ValueError('v0 or omega0 overflows the slide (λ² beyond the float range)')
        if np.any((lam2 < check.FLOAT_MIN) & ((v0 != 0.0) | (w != 0.0))):
            raise ValueError('v0 or omega0 underflows the slide (λ² below 2.2e-308)')
        return self.slide_array_unchecked(v0, omega0)

    def slide_array_unchecked(self, v0, omega0):
        """
        :meth:`slide_array` of float arrays of one shape already checked (internal callers).

        The error analysis plays hundreds of strikes a plan, of speeds its impact bounds.
        """
        w = self.radius * np.abs(omega0)
        lam2 = v0 * v0 + w * w
        vals = self.table.evaluate_unchecked(np.clip(np.arctan2(w, v0), 0.0, HALF_PI))
        x = np.where(omega0 == 0.0, lam2 / (2.0 * self.mu_g), lam2 * vals[..., 0] / self.mu_g)
        x = np.where(v0 == 0.0, 0.0, x)
        th = np.sign(omega0) * lam2 * vals[..., 1] / (self.mu_g * self.radius)
        return x, th

    # -- inverse -----------------------------------------------------------
    def solve_inverse(self, distance, rotation):
        """
        Give (v0 [m/s], ω0 [rad/s]) that stop the object ``distance`` away, turned ``rotation``.

        The ratio θ_f/x_f depends on the velocity angle alone and is monotone
        in it: one root find on the table, then the quadratic scaling.
        """
        d = check.nonnegative('distance', distance, 'm')
        a = check.real('rotation', rotation, 'rad')
        if d > 0.0:
            check.finite_result('distance', d, 'm', 2.0 * self.mu_g * d, 'the slide speed')
        if a != 0.0:
            check.finite_result(
                'rotation', a, 'rad', abs(a) * self.mu_g * self.radius, 'the spin speed'
            )
        if d > 0.0 and abs(a) * self.radius > MAX_SPIN_RATIO * d * (1.0 + 1e-9):
            raise ValueError(
                f'rotation {a:g} rad over distance {d:g} m: |α| R / d = '
                f'{abs(a) * self.radius / d:.3g} exceeds {MAX_SPIN_RATIO:g}, where the strike '
                'is pure spin to within 1e-6 rad and the inverse loses its accuracy; '
                'plan the rotation as a pure spin (distance 0)'
            )
        if a == 0.0:  # pure slide, eq. 27
            return math.sqrt(2.0 * self.mu_g * d), 0.0
        if d == 0.0:  # pure spin, eq. 28
            lam = math.sqrt(
                2.0 * self.kappa * self.table.mean_radius * abs(a) * self.mu_g * self.radius
            )
            return 0.0, math.copysign(lam / self.radius, a)
        beta = self.table.angle_for_ratio_unchecked(abs(a) * self.radius / d)
        xs = self.table.scalar(beta)[0]
        lam = math.sqrt(d * self.mu_g / xs)
        return lam * math.cos(beta), math.copysign(lam * math.sin(beta) / self.radius, a)

    # -- trajectory ----------------------------------------------------------
    def trajectory(self, v0, omega0, n=400, sigma_end=30.0) -> Trajectory:
        """
        States from strike to rest of the exact coupled dynamics, from the tables.

        A state with speed λ and angle β still has λ² X(β)/μg to slide, so the
        path is the rest pose minus what remains, along the master flow of β
        (:meth:`SlideTable.angle_path`); no ODE is solved per call.  The
        :class:`Trajectory` has ``n + 1`` samples, the last one at rest; ``n`` ≥ 4,
        ``sigma_end`` in (6, 700] is the log-speed drop of the last sample before rest.
        """
        n = check.count('n', n, low=4)
        sigma_end = check.real('sigma_end', sigma_end, '', 6.0, 700.0, low_open=True)
        beta0, lam2 = self.velocity_angle(v0, omega0)
        rest = self.slide_full(v0, omega0)
        if lam2 == 0.0:
            return Trajectory.at_rest()
        sign = 1.0 if omega0 >= 0.0 else -1.0
        sigma = np.concatenate(
            [np.linspace(0.0, 6.0, n - n // 4), np.linspace(6.0, sigma_end, n // 4 + 1)[1:]]
        )
        beta = self.table.angle_path(beta0, sigma)
        lam = math.sqrt(lam2) * np.exp(-sigma)
        left = self.table.evaluate(np.clip(beta, 0.0, HALF_PI))
        left[0] = self.table.scalar(beta0)  # exactly the rest pose at σ = 0
        mu_g, radius = self.mu_g, self.radius
        t = rest.duration - lam * left[:, 2] / mu_g
        x = rest.distance - lam * lam * left[:, 0] / mu_g
        theta = rest.rotation - sign * lam * lam * left[:, 1] / (mu_g * radius)
        if v0 == 0.0:  # eqs. 25–28: one of the motions is absent
            x[:] = 0.0
        if omega0 == 0.0:
            theta[:] = 0.0
        t[0] = x[0] = theta[0] = 0.0
        return Trajectory(
            np.append(t, rest.duration),
            np.append(x, rest.distance),
            np.append(theta, rest.rotation),
            np.append(lam * np.cos(beta), 0.0),
            np.append(sign * lam * np.sin(beta) / radius, 0.0),
        )

    def warm_up(self):
        """Build what :meth:`trajectory` needs now rather than on the first call; returns self."""
        self.table.warm_up()
        return self

    # -- the body interface (twists in the body frame of the start pose) ---------------------
    def slide_twist(self, vx, vy, omega) -> Slide:
        """Rest of the slide after a twist: straight along the initial velocity (§3.1)."""
        r = self.slide_full(math.hypot(vx, vy), omega)
        heading = math.atan2(vy, vx)
        return Slide(r.distance * math.cos(heading), r.distance * math.sin(heading),
                     r.rotation, r.duration)

    def inverse_twist(self, x, y, theta):
        """Twist (vx, vy, ω) whose slide rests at (x, y, θ): θ is the literal rotation."""
        v0, omega0 = self.solve_inverse(math.hypot(x, y), theta)
        heading = math.atan2(y, x)
        return v0 * math.cos(heading), v0 * math.sin(heading), omega0

    def trajectory_twist(self, vx, vy, omega, n=200) -> Trajectory:
        """:meth:`trajectory` of the twist, turned into the start body frame."""
        path = self.trajectory(math.hypot(vx, vy), omega, n=max(int(n), 4))
        c, s = math.cos(math.atan2(vy, vx)), math.sin(math.atan2(vy, vx))
        return Trajectory(path.t, c * path.x, path.theta, path.v, path.omega, y=s * path.x,
                          vx=c * path.v, vy=s * path.v)

    def strike(self, striker, pose, contact, normal_yaw, velocity,
               rim_tolerance=None) -> StrikeOutcome:
        """
        Strike at rest at ``pose`` (world frame), §4; the normal is the rim's, through the centre.

        ``normal_yaw`` is accepted for the interface and not needed: on a disc the rim point
        fixes the normal.  ``rim_tolerance`` [m] as in :func:`impact`.
        """
        check.instance('pose', pose, Pose2D)
        hit = impact(self, striker, (pose.x, pose.y), contact, velocity,
                     rim_tolerance=rim_tolerance)
        r = self.slide_full(hit.speed, hit.omega)
        c, s = math.cos(hit.heading), math.sin(hit.heading)
        rest = Pose2D(pose.x + r.distance * c, pose.y + r.distance * s, pose.theta + r.rotation)
        twist = rotate(hit.velocity, -pose.theta) + (hit.omega,)
        return StrikeOutcome(hit, twist, rest, r.duration)

    def strike_for_twist(self, striker, pose, twist, check_speed=True):
        """Return the strike giving the body twist ``twist`` at ``pose`` (:func:`.strike_for`)."""
        vx, vy, omega = twist
        wx, wy = rotate((vx, vy), pose.theta)
        return strike_for(self, striker, (pose.x, pose.y), math.atan2(wy, wx),
                          math.hypot(vx, vy), omega, check_speed=check_speed)

    def cone_limit(self, striker):
        """Return the friction cone's R|ω0|/v0 limit, eq. 38 (:func:`.impact.cone_limit`)."""
        return cone_limit(self, striker)

    def outline(self, n=32):
        """Return the rim as a closed list of ``n + 1`` body-frame points [m]."""
        a = np.linspace(0.0, TWO_PI, int(n) + 1)
        return [(self.radius * math.cos(t), self.radius * math.sin(t)) for t in a]

    def boundary_point(self, pose, contact, tolerance):
        """Nearest rim point to a world contact and the inward normal there, or None off it."""
        dx, dy = contact[0] - pose.x, contact[1] - pose.y
        dist = math.hypot(dx, dy)
        if dist == 0.0 or abs(dist - self.radius) > tolerance:
            return None
        k = self.radius / dist
        return (pose.x + k * dx, pose.y + k * dy), math.atan2(-dy, -dx)

    def contact_shapes(self):
        """Return the rim: one :class:`Circle` of radius R about the centre."""
        return (Circle(0.0, 0.0, self.radius),)

    def distance(self, pose, point):
        """Signed distance [m] from a world point to the rim (exact)."""
        return math.hypot(point[0] - pose.x, point[1] - pose.y) - self.radius

    def support_point(self, pose, yaw):
        """World rim point farthest along ``yaw`` [rad] (exact)."""
        return pose.x + self.radius * math.cos(yaw), pose.y + self.radius * math.sin(yaw)

    # -- shape facts -----------------------------------------------------------
    @property
    def pure_spin_constant(self):
        """θ_f / ω0² for pure spin [s²] (eq. 28)."""
        return self.inertia / (2.0 * self.mu_g * self.mass * self.radius * self.table.mean_radius)


def integrate_slide(obj: SlidingObject, v0, omega0, n=400, rtol=1e-11, s_end=40.0):
    """
    Independent forward integration of eqs. 6–9 in the log-speed variable σ.

    Used for trajectories, the paper's bisection baseline and to check the
    tables.  σ = −ln(λ/λ0) runs over [0, s_end] (default 40, after which
    λ ≤ 4e-18 λ0); ``n`` ≥ 4 samples, ``rtol`` in (0, 0.1].  Raises ArithmeticError when the
    integrator cannot reach ``s_end`` (its step below the spacing of floats: a support or κ
    this extreme is stiffer than DOP853 follows).
    """
    check.instance('obj', obj, SlidingObject)
    n = check.count('n', n, low=4)
    rtol = check.real('rtol', rtol, '', 0.0, 0.1, low_open=True)
    s_end = check.real('s_end', s_end, '', 0.0, 700.0, low_open=True)
    beta0, lam2 = obj.velocity_angle(v0, omega0)
    sign = 1.0 if omega0 >= 0.0 else -1.0
    if lam2 == 0.0:
        return Trajectory.at_rest()
    lam0 = math.sqrt(lam2)
    tab = obj.table
    mu_g, radius = obj.mu_g, obj.radius

    def rhs(s, y):
        beta = min(max(y[0], 0.0), HALF_PI)
        a, b = tab.coefficients_unchecked(beta)
        a, b = float(a), float(b)
        e1, e2 = math.exp(-s), math.exp(-2.0 * s)
        return [-b / a, e1 / a, e2 * math.cos(beta) / a, e2 * math.sin(beta) / a]

    sol = integrate.solve_ivp(
        rhs,
        (0.0, s_end),
        [beta0, 0.0, 0.0, 0.0],
        method='DOP853',
        rtol=rtol,
        atol=1e-14,
        dense_output=True,
    )
    if sol.status != 0:   # its dense output past where it stopped would be extrapolation
        raise ArithmeticError(f'the integration of the slide (v0={v0!r} m/s, '
                              f'omega0={omega0!r} rad/s) stopped at σ = {sol.t[-1]:.6g} of '
                              f'{s_end:g}: {sol.message}')
    s_mid = min(6.0, 0.5 * s_end)
    s = np.concatenate(
        [np.linspace(0.0, s_mid, n - n // 4), np.linspace(s_mid, s_end, n // 4 + 1)[1:]]
    )
    y = sol.sol(s)
    lam = lam0 * np.exp(-s)
    beta = np.clip(y[0], 0.0, HALF_PI)
    speed = np.append(lam[:-1] * np.cos(beta[:-1]), 0.0)
    omega = np.append(sign * lam[:-1] * np.sin(beta[:-1]) / radius, 0.0)
    return Trajectory(
        lam0 * y[1] / mu_g, lam2 * y[2] / mu_g, sign * lam2 * y[3] / (mu_g * radius), speed, omega
    )
