"""
ROS side of the parameter table: descriptors with ranges, validation at declare and set time.

rclpy itself rejects values outside a descriptor's range and sets of
read-only parameters, with a message naming the parameter; the on-set
callback adds what a range cannot say (open bounds, choices, cross-parameter
constraints) and then *builds* the node's derived configuration from the
would-be values.  If that fails (an inertia that makes the table overflow,
say), the set is refused with the reason and the node keeps what it had: a
parameter set always gets a reply and never kills the node.  The table
itself lives in :mod:`impulse_ros.config`.
"""
from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult

# The parameter table and its builders, re-exported for the nodes.
from ..config import cross_check, make_error_model, make_goal_config  # noqa: F401
from ..config import make_neighbour, make_world, neighbour_start, neighbours_specs  # noqa: F401
from ..config import make_object, make_striker, OBJECT, PLANNER, SCENE, SHARED_SIM  # noqa: F401
from ..config import SIM  # noqa: F401

NEIGHBOURS = 'neighbours.names'


def declare_neighbours(node):
    """
    Declare ``neighbours.names`` (read at start-up only) and return the names it holds.

    Each name becomes ``neighbours.<name>.*`` parameters and ``neighbours/<name>/*`` topics;
    a name that cannot be a ROS name part is refused (the executable exits 1 with the reason).
    """
    from rclpy.parameter import Parameter
    d = ParameterDescriptor(description='names of the other objects on the table, each with '
                            'its neighbours.<name>.* parameters and neighbours/<name>/* topics '
                            '(read at start-up only)', read_only=True)
    names = list(node.declare_parameter(NEIGHBOURS, Parameter.Type.STRING_ARRAY, d).value or [])
    return names, neighbours_specs(names)   # ValueError naming a name twice or a bad name


def descriptor(spec):
    """Build the ParameterDescriptor with the spec's description and range (rqt shows it)."""
    d = ParameterDescriptor(description=f'{spec.description} (valid: {spec.range_text()})',
                            read_only=spec.read_only)
    if isinstance(spec.default, (bool, str)) or spec.low is None:
        return d
    if isinstance(spec.default, int):
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    else:
        d.floating_point_range = [
            FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high), step=0.0)
        ]
    return d


def declare(node, specs, build, apply):
    """
    Declare ``specs`` on ``node``; ``build(values)`` derives a configuration, ``apply`` takes it.

    At declare time an invalid value, or a ``build`` that raises, raises
    (the executable exits 1 with the reason).  At set time they refuse the
    set with the reason; an accepted set runs ``apply(built, names)`` with
    what ``build`` made from exactly the accepted values and the names that
    were set (empty at declare time).
    """
    table = {s.name: s for s in specs}
    state = {'declaring': True, 'built': None, 'names': set()}

    def on_set(params):
        values = {n: node.get_parameter(n).value for n in table if node.has_parameter(n)}
        for p in params:
            if p.name == 'use_sim_time' and not state['declaring']:
                return SetParametersResult(successful=False, reason=(
                    'use_sim_time is read at start-up only: a clock source that died later '
                    'would freeze every timeout'))
            spec = table.get(p.name)
            if spec is None:
                continue
            reason = spec.check(p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            values[p.name] = p.value
        reason = cross_check(values)
        if reason is None and not state['declaring']:
            try:
                state['built'] = build(values)
                state['names'] = {p.name for p in params}
            except Exception as exc:  # noqa: B902 - any failure refuses the set, never the node
                reason = f'the new configuration cannot be built: {exc}'
        return SetParametersResult(successful=reason is None, reason=reason or '')

    def on_accepted(_):
        built, state['built'] = state['built'], None
        if built is not None:
            apply(built, state['names'])

    node.add_on_set_parameters_callback(on_set)
    node.declare_parameters('', [(s.name, s.default, descriptor(s)) for s in specs])
    state['declaring'] = False
    apply(build(values(node, specs)), set())
    node.add_post_set_parameters_callback(on_accepted)
    return table


def values(node, specs):
    """Return the current values of ``specs`` on ``node``, by name."""
    return {s.name: node.get_parameter(s.name).value for s in specs}
