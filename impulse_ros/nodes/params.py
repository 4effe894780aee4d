"""
ROS side of the parameter table: descriptors with ranges, validation at declare and set time.

rclpy itself rejects values outside a descriptor's range, at declare and at
set time, with a message naming the parameter and the range; the on-set
callback adds what a range cannot say (open bounds, choices, cross-parameter
constraints).  The table itself lives in :mod:`impulse_ros.config`.
"""

from __future__ import annotations

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)

from ..config import cross_check, make_error_model, make_object, make_striker  # noqa: F401
from ..config import OBJECT, PLANNER, SIM  # noqa: F401


def descriptor(spec):
    """Build the ParameterDescriptor with the spec's description and range (rqt shows it)."""
    d = ParameterDescriptor(description=f'{spec.description} (valid: {spec.range_text()})')
    if isinstance(spec.default, bool) or spec.low is None:
        return d
    if isinstance(spec.default, int):
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    else:
        d.floating_point_range = [
            FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high), step=0.0)
        ]
    return d


def declare(node, specs, on_change=None):
    """
    Declare ``specs`` on ``node`` with validation; raises on an invalid value (declare time).

    ``on_change()`` runs once after the declaration and after every accepted set.
    """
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
        reason = cross_check(values)
        return SetParametersResult(successful=reason is None, reason=reason or '')

    node.add_on_set_parameters_callback(on_set)
    node.declare_parameters('', [(s.name, s.default, descriptor(s)) for s in specs])
    if on_change is not None:
        node.add_post_set_parameters_callback(lambda _: on_change())
        on_change()
    return table


def values(node, specs):
    return {s.name: node.get_parameter(s.name).value for s in specs}
