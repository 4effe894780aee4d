"""
The table: a rectangle of cushions (REP-103 world frame, SI units), or none (endless).

Each cushion is a wall of infinite mass: a half-plane ``o · p ≤ c`` is the table side of it,
``o`` its unit outward normal (from the table into the cushion).
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .. import validate as check

__all__ = ['Table', 'Wall']


@dataclass(frozen=True)
class Wall:
    """One cushion: the table lies where ``normal · p ≤ offset`` (``normal`` points outward)."""

    name: str        #: 'x_min' | 'y_min' | 'x_max' | 'y_max'
    normal: tuple    #: unit outward normal (from the table into the cushion)
    offset: float    #: [m]

    def gap(self, points):
        """Return the distances [m] from the wall of (n × 2) world points inside the table."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return self.offset - (p[:, 0] * self.normal[0] + p[:, 1] * self.normal[1])


@dataclass(frozen=True)
class Table:
    """
    A rectangular table edged by cushions.

    ``bounds`` (x_min, y_min, x_max, y_max) [m] of the playing surface, ``restitution`` e ∈
    [0, 1] and ``friction`` μ ≥ 0 of the cushions (impacts against them, §4's model with an
    infinite-mass body).
    """

    bounds: tuple
    restitution: float = 0.8
    friction: float = 0.2

    def __post_init__(self):
        try:
            x0, y0, x1, y1 = self.bounds
        except (TypeError, ValueError):
            raise ValueError(f'table bounds must be (x_min, y_min, x_max, y_max); got '
                             f'{self.bounds!r}') from None
        names = ('x_min', 'y_min', 'x_max', 'y_max')
        x0, y0, x1, y1 = (check.real(f'table bounds {n}', v, 'm')
                          for n, v in zip(names, (x0, y0, x1, y1)))
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f'table bounds must have x_min < x_max and y_min < y_max; got '
                             f'{(x0, y0, x1, y1)}')
        object.__setattr__(self, 'bounds', (x0, y0, x1, y1))
        object.__setattr__(self, 'restitution',
                           check.real('table restitution', self.restitution, '', 0.0, 1.0))
        object.__setattr__(self, 'friction',
                           check.nonnegative('table friction', self.friction))

    @property
    def walls(self):
        """Return the four cushions as :class:`Wall` (x_min, y_min, x_max, y_max)."""
        x0, y0, x1, y1 = self.bounds
        return (Wall('x_min', (-1.0, 0.0), -x0), Wall('y_min', (0.0, -1.0), -y0),
                Wall('x_max', (1.0, 0.0), x1), Wall('y_max', (0.0, 1.0), y1))

    @property
    def size(self):
        """Return (length along x, width along y) [m]."""
        x0, y0, x1, y1 = self.bounds
        return x1 - x0, y1 - y0

    def contains(self, x, y):
        """Whether the world point (x, y) [m] lies on the table (cushions included)."""
        x0, y0, x1, y1 = self.bounds
        return x0 <= x <= x1 and y0 <= y <= y1 and math.isfinite(x + y)
