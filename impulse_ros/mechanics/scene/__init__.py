"""
A scene: several bodies on a table with cushions, each sliding by its own exact dynamics.

Contacts between outlines, and between an outline and a cushion, are events found as roots
of the gap along the bodies' slides (never a fixed step); each is an impact of two free bodies
(Routh's method, Coulomb friction with stick and slip, Poisson restitution; a cushion is a
body of infinite mass).  See :class:`Scene`.
"""

from .clearance import check_strike, error_paths, Verdict, World
from .route import Blocked, plan_goal_in_world
from .scene import Contact, Scene, SceneOutcome
from .table import Table, Wall

__all__ = ['Blocked', 'Contact', 'Scene', 'SceneOutcome', 'Table', 'Verdict', 'Wall', 'World',
           'check_strike', 'error_paths', 'plan_goal_in_world']
