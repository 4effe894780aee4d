"""
Argument checking shared by every public function of the mechanics (one home per idea).

Conventions: a check names the argument and its unit, runs before any work,
and raises ``TypeError`` for something that is not a real number (strings,
``None``, booleans, complex numbers, arrays where a scalar is due) and
``ValueError`` for NaN, ±inf, values out of range and values whose result
would overflow or underflow the float range (the message says which).
Numbers are returned as ``float`` (counts as ``int``), so callers work on the
checked value.
"""

from __future__ import annotations

import math
import numbers
import sys

import numpy as np

__all__ = [
    'real',
    'positive',
    'nonnegative',
    'count',
    'flag',
    'instance',
    'point',
    'real_array',
    'finite_result',
    'FLOAT_MIN',
]

FLOAT_MIN = sys.float_info.min  #: smallest normal float (2.2e-308)


def _fmt(value, unit):
    return f'{value!r}' + (f' {unit}' if unit else '')


def as_float(name, value, unit=''):
    """Return ``value`` as a float, or raise TypeError naming ``name``."""
    if type(value) is float:              # the common case, without the ABC checks below
        return value
    if isinstance(value, (bool, np.bool_)) or not (
        isinstance(value, numbers.Real)
        or (isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in 'iuf')
    ):
        raise TypeError(
            f'{name} must be a real number' + (f' [{unit}]' if unit else '')
            + f'; got {value!r} ({type(value).__name__})'
        )
    return float(value)


def real(name, value, unit='', low=-math.inf, high=math.inf, low_open=False, high_open=False):
    """Check a finite real number in the interval [low, high] (ends open on request)."""
    v = as_float(name, value, unit)
    if not math.isfinite(v):
        raise ValueError(f'{name} must be finite; got {_fmt(v, unit)}')
    if v < low or (low_open and v == low) or v > high or (high_open and v == high):
        lo = ('(' if low_open else '[') + f'{low:g}'
        hi = f'{high:g}' + (')' if high_open else ']')
        raise ValueError(f'{name} must be in {lo}, {hi}' + f'; got {_fmt(v, unit)}')
    return v


def positive(name, value, unit=''):
    """Check a finite number > 0."""
    v = as_float(name, value, unit)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f'{name} must be a finite number > 0; got {_fmt(v, unit)}')
    return v


def nonnegative(name, value, unit=''):
    """Check a finite number ≥ 0."""
    v = as_float(name, value, unit)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f'{name} must be a finite number ≥ 0; got {_fmt(v, unit)}')
    return v


def count(name, value, low=1, high=None):
    """Check an integer count in [low, high] (booleans and floats are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f'{name} must be an integer; got {value!r} ({type(value).__name__})')
    v = int(value)
    if v < low or (high is not None and v > high):
        rng = f'≥ {low}' if high is None else f'in [{low}, {high}]'
        raise ValueError(f'{name} must be an integer {rng}; got {v}')
    return v


def flag(name, value):
    """Check a boolean switch."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f'{name} must be True or False; got {value!r}')
    return bool(value)


def instance(name, value, cls, what=None):
    """Check that ``value`` is a ``cls`` (or has every attribute in ``what``)."""
    if isinstance(value, cls):
        return value
    if what and all(hasattr(value, a) for a in what):
        return value
    kind = cls.__name__ if isinstance(cls, type) else ' or '.join(c.__name__ for c in cls)
    raise TypeError(f'{name} must be a {kind}; got {value!r} ({type(value).__name__})')


def point(name, value, unit='m'):
    """Check a planar point or vector: two finite real numbers."""
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') or len(value) != 2:
        raise TypeError(f'{name} must be a pair (x, y) [{unit}]; got {value!r}')
    return (
        real(f'{name}[0]', value[0], unit),
        real(f'{name}[1]', value[1], unit),
    )


def real_array(name, value, low=-math.inf, high=math.inf, unit=''):
    """Check an array_like of finite reals in [low, high]; returns a float ndarray."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f'{name} must be an array of real numbers; got {value!r}')
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged nesting and the like
        raise TypeError(f'{name} must be an array of real numbers; got {value!r}') from exc
    if arr.dtype.kind not in 'iuf':
        raise TypeError(f'{name} must be an array of real numbers; got dtype {arr.dtype}')
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} must be finite; got {value!r}')
    if np.any(arr < low) or np.any(arr > high):
        raise ValueError(f'{name} must lie in [{low:g}, {high:g}] {unit}; got {value!r}')
    return arr


def finite_result(name, value, unit, result, what, zero_ok=False):
    """
    Refuse an input whose ``result`` overflows (inf/NaN) or underflows (below 2.2e-308).

    ``name`` and ``value`` are the input to blame, ``what`` the quantity
    computed; ``zero_ok`` lets an exactly zero result through (an input that
    is zero itself).
    """
    r = float(result)
    if not math.isfinite(r):
        raise ValueError(f'{name} {value:g} {unit} overflows {what}'.replace('  ', ' '))
    if r != 0.0 and abs(r) < FLOAT_MIN or (r == 0.0 and not zero_ok):
        raise ValueError(f'{name} {value:g} {unit} underflows {what}'.replace('  ', ' '))
    return r
