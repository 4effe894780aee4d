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

from .friction import make_support
from .slide_table import HALF_PI, SlideTable

__all__ = ['SlidingObject', 'SlideResult', 'Trajectory', 'integrate_slide']


def _check_positive(name, value):
    if not (
        isinstance(value, (int, float, np.floating, np.integer))
        and math.isfinite(value)
        and value > 0
    ):
        raise ValueError(f'{name} must be a finite number > 0; got {value!r}')
    return float(value)


@dataclass(frozen=True)
class Trajectory:
    """
    States of one slide from strike to rest, in the object's initial frame.

    Arrays of equal length; the last sample is the rest state.
    """

    t: np.ndarray  #: time since the strike [s]
    x: np.ndarray  #: distance along the initial velocity [m]
    theta: np.ndarray  #: rotation since the strike [rad], signed like ω0
    v: np.ndarray  #: speed [m/s]
    omega: np.ndarray  #: angular velocity [rad/s]

    @classmethod
    def at_rest(cls):
        """Return the trajectory of an object that does not move."""
        z = np.zeros(1)
        return cls(z, z, z, z, z)


@dataclass(frozen=True)
class SlideResult:
    """Outcome of one slide in the object's initial frame (paper Fig. 1)."""

    distance: float  #: x_f [m], along the initial velocity
    rotation: float  #: θ_f [rad], signed like ω0
    duration: float  #: t_f [s]


class SlidingObject:
    """
    A rotationally symmetric object sliding on a plane with Coulomb friction.

    Parameters (SI)
    ---------------
    mass : kg.  radius : m (rim radius R).
    support : 'disc' | 'ring' | 'annulus' | 'profile' or a SupportDistribution.
    inertia : kg m² about the centre; ``None`` means a uniform solid disc, M R²/2,
        independently of the support (a hockey puck is a solid cylinder on a ring).
    support_inner_radius : m, inner edge of an annulus support.
    support_profile : (radii [m], pressures) for ``support='profile'``.
    friction : surface Coulomb coefficient μ.  gravity : m/s².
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
    ):
        self.mass = _check_positive('mass', mass)
        self.radius = _check_positive('radius', radius)
        self.friction = _check_positive('friction', friction)
        self.gravity = _check_positive('gravity', gravity)
        if inertia is None:
            inertia = 0.5 * self.mass * self.radius**2
        self.inertia = _check_positive('inertia', inertia)
        inner = support_inner_radius
        if not (isinstance(inner, (int, float, np.floating, np.integer)) and math.isfinite(inner)):
            raise ValueError(f'support_inner_radius must be a finite number; got {inner!r}')
        if support == 'annulus' and not (0.0 <= inner < self.radius):
            raise ValueError(
                f'support_inner_radius must be in [0, radius={self.radius}) for an annulus; '
                f'got {inner!r}'
            )
        profile = None
        if support_profile is not None:
            radii, pressures = support_profile
            profile = (np.asarray(radii, dtype=float) / self.radius, pressures)
        self.support = make_support(support, float(inner) / self.radius, profile)
        self.kappa = self.mass * self.radius**2 / self.inertia
        self.table = SlideTable.for_shape(self.support, self.kappa)
        self._mu_g = self.friction * self.gravity

    def __repr__(self):
        return (
            f'SlidingObject(mass={self.mass}, radius={self.radius}, support={self.support!r}, '
            f'inertia={self.inertia}, friction={self.friction}, gravity={self.gravity})'
        )

    def with_friction(self, friction):
        """Return the same object on a surface of another μ (sharing the table)."""
        clone = object.__new__(SlidingObject)
        clone.__dict__.update(self.__dict__)
        clone.friction = _check_positive('friction', friction)
        clone._mu_g = clone.friction * clone.gravity
        return clone

    # -- forward -----------------------------------------------------------
    def _velocity_angle(self, v0, omega0):
        v0 = float(v0)
        omega0 = float(omega0)
        if not (math.isfinite(v0) and math.isfinite(omega0)):
            raise ValueError(f'v0 and omega0 must be finite; got {v0!r}, {omega0!r}')
        if v0 < 0.0:
            raise ValueError(
                f'v0 is a speed along the initial velocity and must be ≥ 0; got {v0!r}'
            )
        w = self.radius * abs(omega0)
        return math.atan2(w, v0), v0 * v0 + w * w

    def slide_full(self, v0, omega0) -> SlideResult:
        """Rest distance [m], signed rotation [rad] and duration [s] for (v0 [m/s], ω0 [rad/s])."""
        beta, lam2 = self._velocity_angle(v0, omega0)
        if lam2 == 0.0:
            return SlideResult(0.0, 0.0, 0.0)
        sign = 1.0 if omega0 >= 0.0 else -1.0
        if omega0 == 0.0:  # pure slide, eq. 27
            return SlideResult(lam2 / (2.0 * self._mu_g), 0.0, math.sqrt(lam2) / self._mu_g)
        if v0 == 0.0:  # pure spin, eq. 28: A(π/2) = κ ρ̄
            k_rho = self.kappa * self.table.mean_radius
            return SlideResult(
                0.0,
                sign * lam2 / (2.0 * k_rho * self._mu_g * self.radius),
                math.sqrt(lam2) / (k_rho * self._mu_g),
            )
        xs, ts, tt = self.table.evaluate_scalar(beta)
        return SlideResult(
            lam2 * xs / self._mu_g,
            sign * lam2 * ts / (self._mu_g * self.radius),
            math.sqrt(lam2) * tt / self._mu_g,
        )

    def slide(self, v0, omega0):
        """Rest (x_f [m] along the initial velocity, signed θ_f [rad]) for (v0 [m/s], ω0)."""
        r = self.slide_full(v0, omega0)
        return r.distance, r.rotation

    def slide_array(self, v0, omega0):
        """Vectorised :meth:`slide` over arrays (v0 ≥ 0): arrays x_f [m], θ_f [rad]."""
        v0, omega0 = np.broadcast_arrays(
            np.asarray(v0, dtype=float), np.asarray(omega0, dtype=float)
        )
        if np.any(~np.isfinite(v0)) or np.any(~np.isfinite(omega0)) or np.any(v0 < 0):
            raise ValueError('v0 must be finite and ≥ 0, omega0 finite')
        w = self.radius * np.abs(omega0)
        lam2 = v0 * v0 + w * w
        vals = self.table.evaluate(np.arctan2(w, v0))
        x = np.where(omega0 == 0.0, lam2 / (2.0 * self._mu_g), lam2 * vals[..., 0] / self._mu_g)
        x = np.where(v0 == 0.0, 0.0, x)
        th = np.sign(omega0) * lam2 * vals[..., 1] / (self._mu_g * self.radius)
        return x, th

    # -- inverse -----------------------------------------------------------
    def solve_inverse(self, distance, rotation):
        """
        Give (v0 [m/s], ω0 [rad/s]) that stop the object ``distance`` away, turned ``rotation``.

        The ratio θ_f/x_f depends on the velocity angle alone and is monotone
        in it: one root find on the table, then the quadratic scaling.
        """
        d = float(distance)
        a = float(rotation)
        if not (math.isfinite(d) and math.isfinite(a)):
            raise ValueError(
                f'distance and rotation must be finite; got {distance!r}, {rotation!r}'
            )
        if d < 0.0:
            raise ValueError(f'distance must be ≥ 0; got {distance!r}')
        if a == 0.0:  # pure slide, eq. 27
            return math.sqrt(2.0 * self._mu_g * d), 0.0
        if d == 0.0:  # pure spin, eq. 28
            lam = math.sqrt(
                2.0 * self.kappa * self.table.mean_radius * abs(a) * self._mu_g * self.radius
            )
            return 0.0, math.copysign(lam / self.radius, a)
        beta = self.table.angle_for_ratio(abs(a) * self.radius / d)
        xs = self.table.evaluate_scalar(beta)[0]
        lam = math.sqrt(d * self._mu_g / xs)
        return lam * math.cos(beta), math.copysign(lam * math.sin(beta) / self.radius, a)

    # -- trajectory ----------------------------------------------------------
    def trajectory(self, v0, omega0, n=400, sigma_end=30.0) -> Trajectory:
        """
        States from strike to rest of the exact coupled dynamics, from the tables.

        A state with speed λ and angle β still has λ² X(β)/μg to slide, so the
        path is the rest pose minus what remains, along the master flow of β
        (:meth:`SlideTable.angle_path`); no ODE is solved per call.  The
        :class:`Trajectory` has ``n + 1`` samples, the last one at rest.
        """
        beta0, lam2 = self._velocity_angle(v0, omega0)
        rest = self.slide_full(v0, omega0)
        if lam2 == 0.0:
            return Trajectory.at_rest()
        sign = 1.0 if omega0 >= 0.0 else -1.0
        sigma = np.concatenate(
            [np.linspace(0.0, 6.0, n - n // 4), np.linspace(6.0, sigma_end, n // 4 + 1)[1:]]
        )
        beta = self.table.angle_path(beta0, sigma)
        lam = math.sqrt(lam2) * np.exp(-sigma)
        left = self.table.evaluate(beta)
        left[0] = self.table.evaluate_scalar(beta0)  # exactly the rest pose at σ = 0
        mu_g, radius = self._mu_g, self.radius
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

    # -- shape facts -----------------------------------------------------------
    @property
    def pure_spin_constant(self):
        """θ_f / ω0² for pure spin [s²] (eq. 28)."""
        return self.inertia / (2.0 * self._mu_g * self.mass * self.radius * self.table.mean_radius)


def integrate_slide(obj: SlidingObject, v0, omega0, n=400, rtol=1e-11, s_end=40.0):
    """
    Independent forward integration of eqs. 6–9 in the log-speed variable σ.

    Used for trajectories, the paper's bisection baseline and to check the
    tables.  σ = −ln(λ/λ0) runs over [0, 40], after which λ ≤ 4e-18 λ0.
    """
    beta0, lam2 = obj._velocity_angle(v0, omega0)
    sign = 1.0 if omega0 >= 0.0 else -1.0
    if lam2 == 0.0:
        return Trajectory.at_rest()
    lam0 = math.sqrt(lam2)
    tab = obj.table
    mu_g, radius = obj._mu_g, obj.radius

    def rhs(s, y):
        beta = min(max(y[0], 0.0), HALF_PI)
        a, b = tab.coefficients(beta)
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
