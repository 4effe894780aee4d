"""
Parameter table of impulse_ros, and the parameter YAML file, without ROS.

One table serves the nodes (which add ROS descriptors, see
``impulse_ros.nodes.params``) and the command-line tools, which read the
same YAML file the nodes read (``/**:`` or a node name, then ``ros__parameters``).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os

import yaml

from .mechanics import ErrorModel, SlidingObject, Striker


def default_config():
    """Path of the shipped parameter YAML: the source tree's, else the installed share's."""
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.normpath(os.path.join(here, '..', 'config', 'impulse_ros.yaml'))
    if os.path.exists(source):
        return source
    from ament_index_python.packages import get_package_share_directory

    return os.path.join(get_package_share_directory('impulse_ros'), 'config', 'impulse_ros.yaml')


@dataclass(frozen=True)
class Spec:
    name: str
    default: object
    description: str
    low: float = None
    high: float = None
    low_open: bool = False  #: reject value == low (ranges are inclusive)
    choices: tuple = ()

    def range_text(self):
        if self.choices:
            return ' | '.join(self.choices)
        if self.low is None:
            return 'any string'
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"

    def check(self, value):
        """Reason string when ``value`` is invalid, else None."""
        if self.choices:
            return (
                None
                if value in self.choices
                else f'{self.name} must be one of {self.range_text()}; got {value!r}'
            )
        if self.low is None:
            return None
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} must be finite in {self.range_text()}; got {value!r}'
        if value < self.low or value > self.high or (self.low_open and value == self.low):
            return f'{self.name} must be in {self.range_text()}; got {value!r}'
        return None


WORKSPACE_LIMIT = 1e3  #: [m] largest |x|, |y| of a pose: farther than any table
ANGLE_LIMIT = 1e3  #: [rad] largest |θ| accepted before wrapping

OBJECT = (
    Spec('frame_id', 'odom', 'world frame of poses and strikes (REP-105)'),
    Spec('object.mass', 0.17, 'object mass [kg]', 0.0, 1e3, True),
    Spec('object.radius', 0.038, 'object rim radius [m]', 0.0, 10.0, True),
    Spec(
        'object.inertia',
        0.0,
        'moment of inertia about the centre [kg m^2]; 0 = uniform solid disc',
        0.0,
        1e3,
    ),
    Spec('object.support', 'ring', 'support distribution', choices=('ring', 'disc', 'annulus')),
    Spec('object.support_inner_radius', 0.0, 'inner radius of an annulus support [m]', 0.0, 10.0),
    Spec(
        'surface.friction',
        0.25,
        'Coulomb friction coefficient between object and surface',
        0.0,
        10.0,
        True,
    ),
    Spec('surface.gravity', 9.81, 'gravitational acceleration [m/s^2]', 0.0, 100.0, True),
    Spec(
        'striker.friction', 0.3, 'Coulomb friction coefficient between striker and rim', 0.0, 10.0
    ),
    Spec('striker.restitution', 0.5, 'coefficient of restitution striker/object', 0.0, 1.0),
    Spec('striker.max_speed', 3.0, 'largest striker speed [m/s]', 0.0, 100.0, True),
)

PLANNER = (
    Spec('goal.position_tolerance', 0.005, 'goal position tolerance [m]', 0.0, 10.0, True),
    Spec('goal.angle_tolerance', 0.05, 'goal angle tolerance [rad]', 0.0, math.pi, True),
    Spec('planner.max_strikes', 6, 'strikes allowed per goal', 1, 100),
    Spec(
        'planner.error.friction_spread',
        0.0,
        "planner's bound on the relative surface friction error",
        0.0,
        0.99,
    ),
    Spec(
        'planner.error.speed',
        0.0,
        "planner's bound on the relative striker speed error",
        0.0,
        0.99,
    ),
    Spec(
        'planner.error.direction',
        0.0,
        "planner's bound on the striker direction error [rad]",
        0.0,
        1.5,
    ),
    Spec(
        'planner.rest_speed',
        1e-3,
        'speed below which the observed puck counts as at rest [m/s]',
        0.0,
        10.0,
        True,
    ),
    Spec(
        'planner.strike_timeout',
        2.0,
        'time to wait for a strike to move the puck [s]',
        0.0,
        3600.0,
        True,
    ),
)

SIM = (
    Spec('sim.rate', 200.0, 'integration and update rate [Hz]', 0.0, 10000.0, True),
    Spec('sim.publish_rate', 50.0, 'rate of puck/pose and puck/odom [Hz]', 0.0, 10000.0, True),
    Spec('sim.initial_x', 0.0, 'initial x [m]', -WORKSPACE_LIMIT, WORKSPACE_LIMIT),
    Spec('sim.initial_y', 0.0, 'initial y [m]', -WORKSPACE_LIMIT, WORKSPACE_LIMIT),
    Spec('sim.initial_theta', 0.0, 'initial yaw [rad]', -ANGLE_LIMIT, ANGLE_LIMIT),
    Spec(
        'sim.time_scale',
        1.0,
        'simulated seconds per wall second (> 1 is faster than real time)',
        0.0,
        1e6,
        True,
    ),
    Spec(
        'sim.noise.friction_spread',
        0.0,
        'relative surface friction spread per strike (uniform)',
        0.0,
        0.99,
    ),
    Spec('sim.noise.speed', 0.0, 'relative striker speed noise (uniform)', 0.0, 0.99),
    Spec('sim.noise.direction', 0.0, 'striker direction noise [rad] (uniform)', 0.0, 1.5),
    Spec('sim.noise.seed', 0, 'random seed of the noise', 0, 2**31 - 1),
)


def cross_check(values):
    """Constraints between parameters; values maps name → value."""
    if values.get('object.support') == 'annulus':
        inner, radius = values.get('object.support_inner_radius'), values.get('object.radius')
        if inner is not None and radius is not None and not inner < radius:
            return (
                f'object.support_inner_radius must be in [0, object.radius={radius:g}) for '
                'an annulus; '
                f'got {inner!r}'
            )
    return None


def load_yaml(path, specs=None):
    """
    Flattened ``ros__parameters`` of a node YAML file, validated against ``specs``.

    Raises ``ValueError`` with one clear line for a missing file, bad YAML or an
    invalid parameter.  Keys not in ``specs`` (other nodes' parameters) are
    ignored; unset parameters take their defaults.
    """
    specs = specs or (OBJECT + PLANNER + SIM)
    try:
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
    except OSError as exc:
        raise ValueError(f'cannot read {path}: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'{path} is not valid YAML: {exc}'.splitlines()[0]) from None
    flat = {}
    for section in doc.values() if isinstance(doc, dict) else ():
        if isinstance(section, dict) and isinstance(section.get('ros__parameters'), dict):
            _flatten(section['ros__parameters'], '', flat)
    table = {s.name: s for s in specs}
    values = {s.name: s.default for s in specs}
    for name, value in flat.items():
        spec = table.get(name)
        if spec is None:
            continue  # parameters of other nodes or tools
        if (
            isinstance(spec.default, float)
            and isinstance(value, int)
            and not isinstance(value, bool)
        ):
            value = float(value)
        if type(value) is not type(spec.default):
            raise ValueError(f'{name} must be a {type(spec.default).__name__}; got {value!r}')
        reason = spec.check(value)
        if reason:
            raise ValueError(reason)
        values[name] = value
    reason = cross_check(values)
    if reason:
        raise ValueError(reason)
    return values


def _flatten(d, prefix, out):
    for k, v in d.items():
        if isinstance(v, dict):
            _flatten(v, f'{prefix}{k}.', out)
        else:
            out[prefix + k] = v


def make_object(v):
    """Build the SlidingObject that the parameter values describe."""
    return SlidingObject(
        v['object.mass'],
        v['object.radius'],
        support=v['object.support'],
        inertia=v['object.inertia'] or None,
        support_inner_radius=v['object.support_inner_radius'],
        friction=v['surface.friction'],
        gravity=v['surface.gravity'],
    )


def make_striker(v):
    return Striker(v['striker.friction'], v['striker.restitution'], v['striker.max_speed'])


def make_error_model(v, prefix):
    return ErrorModel(v[prefix + 'friction_spread'], v[prefix + 'speed'], v[prefix + 'direction'])
