"""
The striker and what it does: its properties, a strike, the velocities it leaves (world frame).

Shared by every kind of object.  REP-103 planar axes (x forward, y left, yaw CCW).
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math

from . import validate as check

__all__ = ['ImpactResult', 'Infeasibility', 'InfeasibleStrike', 'Strike', 'Striker']


class Infeasibility(enum.Enum):
    """Why no strike (or chain of strikes) does what was asked: tell failures apart by this."""

    MAX_SPEED = 'the strike needs more than striker.max_speed'
    OUTSIDE_CONE = 'the velocities lie outside the friction cone'
    NO_FRICTION = 'the striker has no friction to turn the object'
    MISSES = 'the line of action misses the object'
    BLOCKED = 'the object itself blocks the striker from every contact'
    COINCIDE = 'start and goal coincide'
    TOO_FAR = 'the goal is too far away to plan for'
    NO_SINGLE = 'no single strike reaches the goal'
    TOO_MANY = 'the goal is not reachable within max_strikes'


class InfeasibleStrike(ValueError):
    """
    The requested velocities cannot be produced by one strike; ``reason`` says why.

    ``causes`` holds the reasons of the alternatives that were tried and failed (each
    rotation branch, each contact), so a caller can ask whether, say, the speed limit was
    among them without reading the message.
    """

    def __init__(self, message, reason: Infeasibility, causes=()):
        super().__init__(message)
        self.reason = reason
        self.causes = frozenset(causes) | {reason}


@dataclass(frozen=True)
class Striker:
    """Striker properties: contact friction μ_s, restitution e ∈ [0, 1], speed limit [m/s]."""

    friction: float = 0.3
    restitution: float = 0.5
    max_speed: float = 3.0

    def __post_init__(self):
        object.__setattr__(
            self, 'friction', check.nonnegative('striker friction', self.friction)
        )
        object.__setattr__(
            self, 'restitution', check.real('striker restitution', self.restitution, '', 0, 1)
        )
        object.__setattr__(
            self, 'max_speed', check.positive('striker max_speed', self.max_speed, 'm/s')
        )


@dataclass(frozen=True)
class ImpactResult:
    """Object velocities just after impact (world frame)."""

    velocity: tuple  #: (vx, vy) [m/s]
    omega: float  #: [rad/s], counter-clockwise positive
    impulse: tuple  #: (P_n, P_t) [N s] in contact coordinates
    sticking: bool  #: whether the contact stuck (inside the friction cone)

    @property
    def speed(self):
        return math.hypot(*self.velocity)

    @property
    def heading(self):
        return math.atan2(self.velocity[1], self.velocity[0])


@dataclass(frozen=True)
class Strike:
    """Where and how to strike: contact point, approach heading and striker velocity (world)."""

    contact: tuple  #: (x, y) [m], on the rim
    heading: float  #: yaw of the inward contact normal [rad] (the striker's approach)
    velocity: tuple  #: striker velocity (vx, vy) [m/s] at impact

    @property
    def speed(self):
        return math.hypot(*self.velocity)
