"""
Goal logic of impulse_ros, without ROS: state machine, rest detection, estimation, learning.

Rests on :mod:`impulse_ros.mechanics`; the nodes translate messages and timers
into calls here.  Everything takes time as a float [s] on a clock the caller
owns, so tests drive it with synthetic pose streams and a fake clock.
"""
from .calibration import load_calibration, save_calibration
from .estimator import ModelEstimate, Observation, TableEstimator
from .logic import GoalConfig, GoalLogic, StrikeCommand
from .rest import RestDetector, RestEstimate
from .states import GoalState, TERMINAL_STATES
from .table_goals import TableGoals

__all__ = [
    'GoalConfig', 'GoalLogic', 'GoalState', 'ModelEstimate', 'Observation', 'RestDetector',
    'RestEstimate', 'StrikeCommand', 'TableEstimator', 'TableGoals', 'TERMINAL_STATES',
    'load_calibration', 'save_calibration',
]
