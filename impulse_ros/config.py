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
import re

import yaml

from .goal import GoalConfig
from .goal.estimator import RANGES
from .goal.logic import ANGLE_LIMIT, WORKSPACE_LIMIT
from .mechanics import ErrorModel, Pose2D, SlidingObject, Striker
from .mechanics.planar.object import PlanarObject
from .mechanics.scene import Table, World


def default_config(name='impulse_ros.yaml'):
    """
    Return the path of a shipped parameter YAML: the source tree's, else the installed share's.

    ``impulse_ros.yaml`` holds every parameter; ``air_hockey.yaml`` layers a table with three
    neighbours over it.
    """
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.normpath(os.path.join(here, '..', 'config', name))
    if os.path.exists(source):
        return source
    from ament_index_python.packages import get_package_share_directory

    return os.path.join(get_package_share_directory('impulse_ros'), 'config', name)


@dataclass(frozen=True)
class Spec:
    name: str
    default: object
    description: str
    low: float = None
    high: float = None
    low_open: bool = False  #: reject value == low (ranges are inclusive)
    choices: tuple = ()
    read_only: bool = False  #: only at start-up (a set at run time is refused)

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
        if isinstance(self.default, list):
            return self._check_array(value)
        if self.name == 'frame_id' and not value:
            return 'frame_id must name a frame (REP-105, e.g. odom); got an empty string'
        if self.low is None:
            return None
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} must be finite in {self.range_text()}; got {value!r}'
        if value < self.low or value > self.high or (self.low_open and value == self.low):
            return f'{self.name} must be in {self.range_text()}; got {value!r}'
        return None

    def _check_array(self, value):
        """Reason string for a flat x0, y0, x1, y1, … array of finite numbers in range."""
        values = list(value)
        if self.name == 'table.bounds':
            if len(values) != 4:
                return f'table.bounds must be x_min, y_min, x_max, y_max; got {values!r}'
            if not (values[0] < values[2] and values[1] < values[3]):
                return f'table.bounds must have x_min < x_max and y_min < y_max; got {values!r}'
        elif self.name == 'striker.reach' and values == [0.0]:
            return None
        elif len(values) < 6 or len(values) % 2:
            return (f'{self.name} must be a flat x0, y0, x1, y1, … array of at least 3 '
                    f'vertices; got {len(values)} numbers')
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not self.low <= v <= self.high:
                return f'{self.name} values must be finite in {self.range_text()}; got {v!r}'
        return None


THINNEST_ANNULUS = 0.99     #: largest inner/outer radius of an annulus; thinner is a ring
KAPPA_RANGE = (1e-2, 1e2)   #: physical M R² / I: I from 1 % to 100× that of a ring


def _spec(name, default, description, low=None, high=None, low_open=False, **kw):
    return Spec(name, default, description, low, high, low_open, **kw)


OBJECT = (
    _spec('frame_id', 'odom', 'world frame of poses and strikes (REP-105)'),
    _spec('object.mass', 0.17, 'object mass [kg]', 1e-3, 100.0),
    _spec('object.radius', 0.038, 'object rim radius [m] (barbell: radius of the end discs)',
          1e-3, 1.0),
    _spec('object.inertia', 0.0, 'moment of inertia about the centre [kg m^2]; '
          '0 = uniform solid disc', 0.0, 100.0),
    _spec('object.support', 'ring', 'support distribution (barbell and polygon: non-symmetric)',
          choices=('ring', 'disc', 'annulus', 'barbell', 'polygon')),
    _spec('object.length', 0.12, 'barbell rod length between the two masses [m]', 1e-3, 2.0),
    _spec('object.mass_ratio', 0.5, 'barbell: share of the mass at the +x end', 0.05, 0.95),
    _spec('object.vertices', [-0.06, -0.02, 0.06, -0.02, 0.06, 0.02, -0.06, 0.02],
          'polygon vertices in the body frame, x0, y0, x1, y1, … [m], area centroid at 0',
          -1.0, 1.0),
    _spec('object.support_inner_radius', 0.0, 'inner radius of an annulus support [m]',
          0.0, 1.0),
    _spec('surface.friction', 0.25, 'Coulomb friction coefficient, object on surface',
          *RANGES[0]),
    _spec('surface.gravity', 9.81, 'gravitational acceleration [m/s^2]', 0.1, 100.0),
    _spec('striker.friction', 0.3, 'Coulomb friction coefficient, striker on rim', *RANGES[2]),
    _spec('striker.restitution', 0.5, 'coefficient of restitution striker/object', *RANGES[1]),
    _spec('striker.max_speed', 3.0, 'largest striker speed [m/s]', 0.0, 20.0, True),
)

PLANNER = (
    _spec('goal.position_tolerance', 0.005, 'goal position tolerance [m]', 0.0, 1.0, True),
    _spec('goal.angle_tolerance', 0.05, 'goal angle tolerance [rad]', 0.0, math.pi, True),
    _spec('planner.max_strikes', 6, 'strikes allowed per goal', 1, 100),
    _spec('planner.error.friction_spread', 0.0,
          "planner's bound on the relative surface friction error", 0.0, 0.99),
    _spec('planner.error.speed', 0.0, "planner's bound on the relative striker speed error",
          0.0, 0.99),
    _spec('planner.error.direction', 0.0,
          "planner's bound on the striker direction error [rad]", 0.0, 1.5),
    _spec('planner.error.distribution', 'uniform',
          'the planner.error.* values are half-widths (uniform) or standard deviations '
          '(normal: several strikes then answer "eventually")', choices=('uniform', 'normal')),
    _spec('planner.rest_speed', 1e-3,
          'physical floor of the rest test: slower than this counts as still [m/s]',
          0.0, 1.0, True),
    _spec('planner.strike_timeout', 2.0, 'time for a strike to move the puck [s]',
          0.0, 60.0, True),
    _spec('planner.pose_timeout', 1.0,
          'pose silence that fails the goal; no plan from an older pose [s]', 0.0, 60.0, True),
    _spec('planner.learn', True, 'learn surface friction, restitution and striker friction'),
    _spec('planner.confidence', 1.5,
          'standard deviations of the learnt and tracker uncertainty inside the error bounds',
          0.0, 5.0),
    _spec('planner.prior_sigma', 0.3,
          'prior standard deviation of the learnt log parameters', 0.01, 2.0),
    _spec('planner.calibration_file', '',
          'JSON file of the learnt table (load at start, write after each update); '
          'empty = off'),
)

SIM = (
    _spec('sim.rate', 200.0, 'update rate [Hz]', 1.0, 2000.0),
    _spec('sim.publish_rate', 50.0, 'rate of puck/pose and puck/odom [Hz]', 1.0, 1000.0),
    _spec('sim.initial_x', 0.0, 'initial x [m]', -WORKSPACE_LIMIT, WORKSPACE_LIMIT,
          read_only=True),
    _spec('sim.initial_y', 0.0, 'initial y [m]', -WORKSPACE_LIMIT, WORKSPACE_LIMIT,
          read_only=True),
    _spec('sim.initial_theta', 0.0, 'initial yaw [rad]', -ANGLE_LIMIT, ANGLE_LIMIT,
          read_only=True),
    _spec('sim.time_scale', 1.0,
          'simulated seconds per wall second (> 1 is faster than real time); the planner '
          'reads it too, to convert what it times into physical seconds', 0.0, 1000.0, True),
    _spec('sim.command_timeout', 0.5,
          'largest age or lead of a command stamp, and the wait for its other half [s]',
          0.0, 60.0, True),
    _spec('sim.orientation_tolerance', 0.1,
          'largest disagreement of a strike pose yaw with the contact normal [rad]',
          0.0, math.pi, True),
    _spec('sim.noise.friction_spread', 0.0,
          'relative surface friction spread per strike (uniform)', 0.0, 0.99),
    _spec('sim.noise.speed', 0.0, 'relative striker speed noise (uniform)', 0.0, 0.99),
    _spec('sim.noise.direction', 0.0, 'striker direction noise [rad] (uniform)', 0.0, 1.5),
    _spec('sim.noise.seed', 0, 'random seed of strike and tracker noise', 0, 2**31 - 1),
    _spec('sim.pose_noise.position', 0.0, 'tracker noise σ per axis on puck/pose [m]',
          0.0, 0.1),
    _spec('sim.pose_noise.angle', 0.0, 'tracker noise σ on puck/pose yaw [rad]', 0.0, 1.0),
    _spec('sim.pose_dropout', 0.0, 'fraction of puck/pose samples dropped', 0.0, 0.99),
    _spec('sim.pose_latency', 0.0, 'delay of puck/pose behind the truth [s]', 0.0, 5.0),
    _spec('sim.pose_outliers', 0.0, 'fraction of puck/pose samples 5 cm off', 0.0, 0.5),
)

ENDLESS = 1000.0   #: [m] half-size of the default table: no cushion anywhere near

SCENE = (
    _spec('table.bounds', [-ENDLESS, -ENDLESS, ENDLESS, ENDLESS],
          'the table inside its cushions: x_min, y_min, x_max, y_max [m] (default: endless)',
          -ENDLESS, ENDLESS),
    _spec('table.restitution', 0.8, 'coefficient of restitution of the cushions', 0.0, 1.0),
    _spec('table.friction', 0.2, 'Coulomb friction coefficient, object on cushion', 0.0, 2.0),
    _spec('scene.restitution', 0.9, 'coefficient of restitution between objects', 0.0, 1.0),
    _spec('scene.friction', 0.1, 'Coulomb friction coefficient between objects', 0.0, 2.0),
    _spec('striker.radius', 0.02, "radius of the striker's head (a disc) [m]", 1e-3, 0.5),
    _spec('striker.reach', [0.0], 'polygon of the contact points the striker reaches, world '
          'frame, x0, y0, x1, y1, … [m]; [0.0] = the whole table', -ENDLESS, ENDLESS),
    _spec('scene.margin', 0.005, 'clearance kept from cushions and neighbours [m]', 0.0, 0.5),
)
FIRST_OBJECT = 'puck'   #: the first object's name (object.*, puck/*); no neighbour's
#: What a neighbour ``neighbours.<name>.`` takes of ``object.*``, and where the sim puts it.
NEIGHBOUR_FIELDS = ('support', 'mass', 'radius', 'inertia', 'support_inner_radius', 'length',
                    'mass_ratio', 'vertices')


def neighbours_specs(names):
    """
    Return the specs of every neighbour in ``names`` (``neighbours.names``), checked.

    ValueError for a value that is not a list of names, a name twice, or a name that cannot be
    a ROS name part (:func:`neighbour_specs`).
    """
    if not (isinstance(names, list) and all(isinstance(n, str) for n in names)):
        raise ValueError(f'neighbours.names must be a list of names; got {names!r}')
    if len(set(names)) != len(names):
        raise ValueError(f'neighbours.names names an object twice: {names}')
    return tuple(s for name in names for s in neighbour_specs(name))


#: A neighbour's name: one token of a ROS topic name (rcl refuses a leading digit, non-ASCII)
NEIGHBOUR_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
LONGEST_NAME = 64           #: characters of a neighbour's name (its topics stay short)


def neighbour_specs(name):
    """Return the read-only parameter specs of neighbour ``name`` (``neighbours.<name>.*``)."""
    if not NEIGHBOUR_NAME.fullmatch(name) or len(name) > LONGEST_NAME:
        raise ValueError(f'neighbours.names: {name!r} must be an ASCII letter, then letters, '
                         f'digits and _, at most {LONGEST_NAME} in all (a token of its topics '
                         f'neighbours/<name>/…)')
    if name == FIRST_OBJECT:
        raise ValueError(f"neighbours.names: {FIRST_OBJECT!r} is the first object's name "
                         '(object.*, puck/*)')
    table = {s.name: s for s in OBJECT}
    out = [Spec(f'neighbours.{name}.{f}', *_fields(table[f'object.{f}']), read_only=True)
           for f in NEIGHBOUR_FIELDS]
    for axis, spec in (('x', 'sim.initial_x'), ('y', 'sim.initial_y'),
                       ('theta', 'sim.initial_theta')):
        s = next(t for t in SIM if t.name == spec)
        out.append(Spec(f'neighbours.{name}.initial_{axis}', *_fields(s), read_only=True))
    return tuple(out)


def _fields(spec):
    return (spec.default, spec.description, spec.low, spec.high, spec.low_open, spec.choices)


#: Parameters both nodes declare (the planner converts its clock with sim.time_scale).
SHARED_SIM = tuple(s for s in SIM if s.name == 'sim.time_scale')


def cross_check(values):
    """Constraints between parameters; values maps name → value."""
    if values.get('object.support') == 'annulus':
        inner, radius = values.get('object.support_inner_radius'), values.get('object.radius')
        if inner is not None and radius is not None and not inner <= THINNEST_ANNULUS * radius:
            return (f'object.support_inner_radius must be in [0, {THINNEST_ANNULUS:g} × '
                    f'object.radius = {THINNEST_ANNULUS * radius:g}] for an annulus (use '
                    f"support 'ring' for a thinner rim); got {inner!r}")
    mass, radius, inertia = (values.get(k) for k in ('object.mass', 'object.radius',
                                                     'object.inertia'))
    if values.get('object.support') == 'barbell' and values.get('object.inertia'):
        return 'object.inertia must be 0 for a barbell: it follows from its two point masses'
    if values.get('object.support') == 'polygon':
        return None   # the polygon's own constructor checks its inertia and centroid
    if inertia and mass and radius:
        kappa = mass * radius * radius / inertia
        if not KAPPA_RANGE[0] <= kappa <= KAPPA_RANGE[1]:
            low, high = (mass * radius * radius / k for k in KAPPA_RANGE[::-1])
            return (f'object.inertia must be 0 (solid disc) or in [{low:.3g}, {high:.3g}] '
                    f'kg m^2 (1 % to 100× M R² for this mass and radius); got {inertia!r}')
    return None


def load_yaml(path, specs=None):
    """
    Flattened ``ros__parameters`` of node YAML files, validated against ``specs``.

    ``path``: one file, or a sequence of files layered as ``--params-file`` layers them
    (a later file's value wins).  With the default specs, ``neighbours.names`` and each
    named neighbour's ``neighbours.<name>.*`` are read too.  Raises ``ValueError`` with one
    clear line for a missing file, bad YAML or an invalid parameter.  Keys not in ``specs``
    (other nodes' parameters) are ignored; unset parameters take their defaults.
    """
    flat = {}
    for one in [path] if isinstance(path, (str, os.PathLike)) else path:
        flat.update(_parameters_of(one))
    if specs is not None:
        return _checked(flat, specs)
    names = flat.get('neighbours.names', [])
    specs = OBJECT + PLANNER + SIM + SCENE + neighbours_specs(names)
    return dict(_checked(flat, specs), **{'neighbours.names': list(names)})


def _parameters_of(path):
    """Return the flattened ``ros__parameters`` of every node section of one YAML file."""
    try:
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
    except OSError as exc:
        raise ValueError(f'cannot read {path}: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'{path} is not valid YAML: {exc}'.splitlines()[0]) from None
    out = {}
    for section in doc.values() if isinstance(doc, dict) else ():
        if isinstance(section, dict) and isinstance(section.get('ros__parameters'), dict):
            _flatten(section['ros__parameters'], '', out)
    return out


def _checked(flat, specs):
    """Return the values of ``specs``: their defaults, then ``flat``'s, each checked."""
    table = {s.name: s for s in specs}
    values = {s.name: s.default for s in specs}
    for name, value in flat.items():
        spec = table.get(name)
        if spec is None:
            continue  # parameters of other nodes or tools
        if isinstance(spec.default, float) and isinstance(value, int) \
                and not isinstance(value, bool):
            value = float(value)
        if isinstance(spec.default, list) and isinstance(value, list):
            value = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x
                     for x in value]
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
    """Build the object the parameter values describe: a SlidingObject or a PlanarObject."""
    support, mass = v['object.support'], v['object.mass']
    if support == 'barbell':
        return PlanarObject.barbell(mass, v['object.length'], v['object.mass_ratio'],
                                    end_radius=v['object.radius'],
                                    friction=v['surface.friction'], gravity=v['surface.gravity'])
    if support == 'polygon':
        flat = [float(x) for x in v['object.vertices']]
        return PlanarObject.polygon(list(zip(flat[0::2], flat[1::2])), mass,
                                    friction=v['surface.friction'],
                                    inertia=v['object.inertia'] or None,
                                    gravity=v['surface.gravity'])
    return SlidingObject(
        v['object.mass'],
        v['object.radius'],
        support=v['object.support'],
        inertia=v['object.inertia'] or None,
        support_inner_radius=(v['object.support_inner_radius']
                              if v['object.support'] == 'annulus' else 0.0),
        friction=v['surface.friction'],
        gravity=v['surface.gravity'],
    )


def make_neighbour(v, name):
    """Build neighbour ``name``'s body from ``neighbours.<name>.*`` (and the surface)."""
    own = {f'object.{f}': v[f'neighbours.{name}.{f}'] for f in NEIGHBOUR_FIELDS}
    return make_object({**v, **own})


def neighbour_start(v, name):
    """Return the sim's start pose of neighbour ``name``."""
    return Pose2D(*(v[f'neighbours.{name}.initial_{a}'] for a in ('x', 'y', 'theta')))


def neighbours_at_start(v):
    """Return {name: (body, start pose)} of every neighbour in ``neighbours.names``."""
    return {n: (make_neighbour(v, n), neighbour_start(v, n))
            for n in v.get('neighbours.names', [])}


def make_world(v, neighbours):
    """
    Build the planner's :class:`World` from the scene parameters and ``neighbours``.

    ``neighbours`` maps names to (body, pose); ``table.bounds`` at the default means no
    table (endless), ``striker.reach`` [0.0] a striker that reaches the whole table.
    """
    bounds = tuple(v['table.bounds'])
    table = None if max(abs(b) for b in bounds) >= ENDLESS else Table(
        bounds, v['table.restitution'], v['table.friction'])
    flat = [float(x) for x in v['striker.reach']]
    reach = None if flat == [0.0] else tuple(zip(flat[0::2], flat[1::2]))
    return World(table, dict(neighbours), v['striker.radius'], reach, v['scene.margin'],
                 v['scene.restitution'], v['scene.friction'])


def make_striker(v):
    """Build the Striker that the parameter values describe."""
    return Striker(v['striker.friction'], v['striker.restitution'], v['striker.max_speed'])


def make_error_model(v, prefix):
    """Build the ErrorModel of the parameters under ``prefix`` (planner.error. or sim.noise.)."""
    return ErrorModel(v[prefix + 'friction_spread'], v[prefix + 'speed'], v[prefix + 'direction'],
                      distribution=v.get(prefix + 'distribution', 'uniform'))


def make_goal_config(v):
    """Build the goal logic's :class:`GoalConfig` from the planner's parameter values."""
    return GoalConfig(
        position_tolerance=v['goal.position_tolerance'],
        angle_tolerance=v['goal.angle_tolerance'],
        max_strikes=v['planner.max_strikes'],
        strike_timeout=v['planner.strike_timeout'],
        pose_timeout=v['planner.pose_timeout'],
        rest_speed=v['planner.rest_speed'],
        learn=v['planner.learn'],
        time_scale=v.get('sim.time_scale', 1.0),
        error_model=make_error_model(v, 'planner.error.'),
        confidence=v['planner.confidence'])
