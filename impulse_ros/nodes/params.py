"""Parameters shared by the nodes: declared with descriptors and ranges, validated on set.

One table serves both nodes (they read the same YAML file).  rclpy itself
rejects values outside a descriptor's range, at declare and at set time, with
a message naming the parameter and the range; the on-set callback adds what a
range cannot say (open bounds, choices, cross-parameter constraints).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult

from ..mechanics import ErrorModel, SlidingObject, Striker


@dataclass(frozen=True)
class Spec:
    name: str
    default: object
    description: str
    low: float = None
    high: float = None
    low_open: bool = False     #: reject value == low (ranges are inclusive)
    choices: tuple = ()

    def range_text(self):
        if self.choices:
            return ' | '.join(self.choices)
        if self.low is None:
            return 'any string'
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"

    def descriptor(self):
        d = ParameterDescriptor(description=f'{self.description} (valid: {self.range_text()})')
        if isinstance(self.default, bool) or self.low is None:
            return d
        if isinstance(self.default, int):
            d.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high), step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(self.low), to_value=float(self.high),
                                                         step=0.0)]
        return d

    def check(self, value):
        """Reason string when ``value`` is invalid, else None."""
        if self.choices:
            return None if value in self.choices else f'{self.name} must be one of {self.range_text()}; got {value!r}'
        if self.low is None:
            return None
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} must be finite in {self.range_text()}; got {value!r}'
        if value < self.low or value > self.high or (self.low_open and value == self.low):
            return f'{self.name} must be in {self.range_text()}; got {value!r}'
        return None


INF = 1e9  # "unbounded" upper end that still fits a descriptor range

OBJECT = (
    Spec('frame_id', 'odom', 'world frame of poses and strikes (REP-105)'),
    Spec('object.mass', 0.17, 'object mass [kg]', 0.0, 1e3, True),
    Spec('object.radius', 0.038, 'object rim radius [m]', 0.0, 10.0, True),
    Spec('object.inertia', 0.0, 'moment of inertia about the centre [kg m^2]; 0 = uniform solid disc', 0.0, 1e3),
    Spec('object.support', 'ring', 'support distribution', choices=('ring', 'disc', 'annulus')),
    Spec('object.support_inner_radius', 0.0, 'inner radius of an annulus support [m]', 0.0, 10.0),
    Spec('surface.friction', 0.25, 'Coulomb friction coefficient between object and surface', 0.0, 10.0, True),
    Spec('surface.gravity', 9.81, 'gravitational acceleration [m/s^2]', 0.0, 100.0, True),
    Spec('striker.friction', 0.3, 'Coulomb friction coefficient between striker and rim', 0.0, 10.0),
    Spec('striker.restitution', 0.5, 'coefficient of restitution striker/object', 0.0, 1.0),
    Spec('striker.max_speed', 3.0, 'largest striker speed [m/s]', 0.0, 100.0, True),
)

PLANNER = (
    Spec('goal.position_tolerance', 0.005, 'goal position tolerance [m]', 0.0, 10.0, True),
    Spec('goal.angle_tolerance', 0.05, 'goal angle tolerance [rad]', 0.0, math.pi, True),
    Spec('planner.max_strikes', 6, 'strikes allowed per goal', 1, 100),
    Spec('planner.error.friction_spread', 0.0, "planner's bound on the relative surface friction error", 0.0, 0.99),
    Spec('planner.error.speed', 0.0, "planner's bound on the relative striker speed error", 0.0, 0.99),
    Spec('planner.error.direction', 0.0, "planner's bound on the striker direction error [rad]", 0.0, 1.5),
    Spec('planner.rest_speed', 1e-3, 'speed below which the observed puck counts as at rest [m/s]', 0.0, 10.0, True),
    Spec('planner.strike_timeout', 2.0, 'time to wait for a strike to move the puck [s]', 0.0, 3600.0, True),
)

SIM = (
    Spec('sim.rate', 200.0, 'integration and update rate [Hz]', 0.0, 10000.0, True),
    Spec('sim.publish_rate', 50.0, 'rate of puck/pose and puck/odom [Hz]', 0.0, 10000.0, True),
    Spec('sim.initial_x', 0.0, 'initial x [m]', -INF, INF),
    Spec('sim.initial_y', 0.0, 'initial y [m]', -INF, INF),
    Spec('sim.initial_theta', 0.0, 'initial yaw [rad]', -INF, INF),
    Spec('sim.time_scale', 1.0, 'simulated seconds per wall second (> 1 is faster than real time)', 0.0, 1e6, True),
    Spec('sim.noise.friction_spread', 0.0, 'relative surface friction spread per strike (uniform)', 0.0, 0.99),
    Spec('sim.noise.speed', 0.0, 'relative striker speed noise (uniform)', 0.0, 0.99),
    Spec('sim.noise.direction', 0.0, 'striker direction noise [rad] (uniform)', 0.0, 1.5),
    Spec('sim.noise.seed', 0, 'random seed of the noise', 0, 2 ** 31 - 1),
)


def _cross_check(values):
    """Constraints between parameters; values maps name → value."""
    if values.get('object.support') == 'annulus':
        inner, radius = values.get('object.support_inner_radius'), values.get('object.radius')
        if inner is not None and radius is not None and not inner < radius:
            return (f'object.support_inner_radius must be in [0, object.radius={radius:g}) for an annulus; '
                    f'got {inner!r}')
    return None


def declare(node, specs):
    """Declare ``specs`` on ``node`` with validation; raises on an invalid value (declare time)."""
    table = {s.name: s for s in specs}

    def on_set(params):
        values = {n: node.get_parameter(n).value for n in table if node.has_parameter(n)}
        for p in params:
            spec = table.get(p.name)
            if spec is None:
                continue
            reason = spec.check(p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            values[p.name] = p.value
        reason = _cross_check(values)
        return SetParametersResult(successful=reason is None, reason=reason or '')

    node.add_on_set_parameters_callback(on_set)
    node.declare_parameters('', [(s.name, s.default, s.descriptor()) for s in specs])
    return table


def values(node, specs):
    return {s.name: node.get_parameter(s.name).value for s in specs}


def make_object(v):
    """SlidingObject from parameter values."""
    return SlidingObject(v['object.mass'], v['object.radius'], support=v['object.support'],
                         inertia=v['object.inertia'] or None,
                         support_inner_radius=v['object.support_inner_radius'],
                         friction=v['surface.friction'], gravity=v['surface.gravity'])


def make_striker(v):
    return Striker(v['striker.friction'], v['striker.restitution'], v['striker.max_speed'])


def make_error_model(v, prefix):
    return ErrorModel(v[prefix + 'friction_spread'], v[prefix + 'speed'], v[prefix + 'direction'])
