"""States of one goal, shared by the planner and the goal client."""
import enum


class GoalState(str, enum.Enum):
    """
    Where a goal is; the value is what ``diagnostics`` reports as the status message.

    ``PLANNING`` waits for a fresh pose at rest and plans; ``STRIKING`` has sent
    a strike and waits for the motion it causes; ``SLIDING`` has seen that
    motion and waits for rest.  The other four are terminal: every goal ends
    in exactly one of them.
    """

    PLANNING = 'planning'
    STRIKING = 'striking'
    SLIDING = 'sliding'
    SUCCEEDED = 'succeeded'
    FAILED = 'failed'
    REJECTED = 'rejected'
    PREEMPTED = 'preempted'

    @property
    def terminal(self):
        """Whether the goal has ended."""
        return self in TERMINAL_STATES


TERMINAL_STATES = frozenset({GoalState.SUCCEEDED, GoalState.FAILED, GoalState.REJECTED,
                             GoalState.PREEMPTED})
