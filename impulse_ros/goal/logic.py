"""
The goal state machine: from a goal pose to rest within tolerance, or a reason why not.

One :class:`GoalLogic` serves one planner.  The planner node feeds it poses,
goals and timer ticks with the time of its clock [s]; it answers through
three callbacks: ``strike(command)`` (send it now), ``status(task)`` (a
state change to report) and ``model(estimate)`` (the table was re-estimated).

Every goal ends (``GoalState``): succeeded, failed, rejected or preempted.
A goal fails when the pose stream falls silent for ``pose_timeout``, when a
slide does not come to rest within a bound derived from its plan, or when the
strikes run out; a strike that moves nothing within ``strike_timeout`` (or
that the striker refused, :meth:`GoalLogic.on_refusal`) is reported and planned
again, and a goal whose same strike moved nothing twice fails naming why.  The
planner never plans from a pose older than ``pose_timeout`` and never strikes a
puck that is not at rest (see :mod:`.rest`).  Physical durations (rest windows,
slide times) are clock seconds times ``time_scale``, so a faster-than-real-time
sim is understood.

Plans may be made elsewhere (``planner``: an executor, as the planner node's thread): the
logic hands over a snapshot of what the plan needs and goes on taking poses and ticks; when
the plan is done (``wake``; or within ``PLAN_WAIT``, when the step waits for it and strikes
at once) the next step takes it, unless the world it was made for has
gone (another goal, a new model, the object or a neighbour moved, another object sliding):
then it plans again, from what is known now.  So no plan, however slow, holds up a pose or
a status, and none is struck on a world that has changed.  So it is with learning: a finished
strike is learnt on the planner's thread, on a snapshot of the estimator, which takes it once
it is done unless the estimator has changed since (then it is learnt again from the estimator
as it is); the next plan waits for it.  A plan's report (the first
strike's error bounds, the verdict) is no part of the strike: the strike is sent first, the
planner then computes the report, and the STRIKING status says it once it is in (the goal
moves on after; a status due before, say a preemption, says the strike without it, and so does
a report not in within ``REPORT_WAIT``: the goal is never left unwatched behind one).
Without a planner, plans are made at once, in the step (the ROS-free loop and most tests).

Time is honest: a strike's clock starts when it is sent, read from ``clock``
after the plan is made, and the rest detector then counts only motion away
from the pose the plan started from, so poses queued while the planner was
busy never pass for the strike's outcome.  Nothing raised inside planning,
learning or the machine ends the node: it ends the goal, with the reason.
Learning takes only what the models can explain (:meth:`TableEstimator.update`
gates it); a strike whose track shows it moved nothing, or moved again after it
had stopped (a bump), is not learnt from, and the rejection is counted.
"""
from __future__ import annotations

from concurrent import futures
from dataclasses import dataclass, field, replace
import functools
import math
import traceback

from .contacts import ShotRecord
from .estimator import observe_slide, Rejection, TableEstimator
from .rest import RestDetector
from .states import GoalState
from ..mechanics import ErrorModel, InfeasibleStrike, Pose2D, wrap_angle
from ..mechanics.scene import Blocked, plan_goal_in_world, World
from ..mechanics.shapes import prepare_plans, progress_trajectory

__all__ = ['GoalConfig', 'GoalLogic', 'GoalTask', 'StrikeCommand', 'ANGLE_LIMIT', 'REPORT_WAIT',
           'WORKSPACE_LIMIT', 'goal_problem']

WORKSPACE_LIMIT = 1e3   #: [m] largest |x|, |y| of a goal: farther than any table
ANGLE_LIMIT = 1e6       #: [rad] larger yaws lose the precision that wrapping needs (ulp > 1e-10)
SLIDE_BOUND_FACTOR = 3.0   #: a slide may last this many times its prediction (μ a third of μ̂)
SLIDE_BOUND_MARGIN = 1.0   #: [s] clock time on top, for rest detection
E12 = (1.0, 1.2, 1.5, 1.8, 2.2, 2.7, 3.3, 3.9, 4.7, 5.6, 6.8, 8.2, 10.0)
NEGLIGIBLE_TURN = 1e-5     #: [rad] a start-pose error this small moves nothing (10 µm at 1 m)
STALL = 0.2                #: [s] a gap between steps this long means the planner was busy
REST_PRECISION = 60.0      #: plan once the rest pose is known to tolerance / this ...
MAX_REST_SAMPLES = 200     #: ... or from this many still samples at the most ...
MAX_REST_WAIT = 5.0        #: [s] ... or after this long at rest, with the σ it has then
LEARN_AFTER = 0.3          #: [s] at rest before a slide is learnt from: a bump shows by then
STILL_SIGMAS = 6.0         #: a rest this close to the start (in σ, + 0.5 mm) moved nothing
SAME_STRIKE = (2e-3, 0.02)  #: [m], relative speed: a strike this close repeats another
PLAN_WAIT = 0.01           #: [s] a plan made elsewhere this quickly is struck in the same step
#: [s] longest the goal waits for its strike's report (a box's takes 0.3–0.7 s): then the
#: strike is said without it and the goal goes on (a many-sided polygon's takes 7–57 s)
REPORT_WAIT = 1.5


@dataclass(frozen=True)
class GoalConfig:
    """What the goal logic needs from the planner's parameters (SI units)."""

    position_tolerance: float = 0.005
    angle_tolerance: float = 0.05
    max_strikes: int = 6
    strike_timeout: float = 2.0     #: [clock s] for a strike to move the object
    pose_timeout: float = 1.0       #: [clock s] of pose silence that ends a goal
    rest_speed: float = 1e-3        #: [m/s] physical floor of the rest test
    learn: bool = True
    time_scale: float = 1.0         #: physical seconds per clock second
    error_model: ErrorModel = ErrorModel()   #: configured per-strike errors
    confidence: float = 1.5         #: σ of learnt and tracker uncertainty inside the error bounds


@dataclass(frozen=True)
class StrikeCommand:
    """A strike to send now: the plan and the goal it serves."""

    goal_id: str
    plan: object                    #: mechanics.StrikePlan


@dataclass
class GoalTask:
    """Book-keeping of one goal: what ``diagnostics`` reports."""

    id: str  # noqa: A003 - the goal id, as diagnostics names it
    goal: Pose2D
    arrival: float
    state: GoalState = GoalState.PLANNING
    strikes: int = 0
    reason: str = ''
    plan: object = None             #: current StrikePlan
    bounds: object = None
    verdict: object = None
    planned_strikes: int = 0
    strike_time: float = None
    deadline: float = None
    pose: Pose2D = None             #: latest rest-pose estimate (or raw pose)
    extra: dict = field(default_factory=dict)
    #: strikes of this goal that moved nothing, each with why (a refusal's text, or '')
    no_motion: list = field(default_factory=list)
    subject: str = 'puck'           #: the name of the object the goal moves


@dataclass(frozen=True)
class _PlanRequest:
    """Everything one plan is made from: a snapshot, so another thread may compute it."""

    obj: object
    striker: object
    start: Pose2D
    goal: Pose2D
    model: ErrorModel
    world: World
    tolerances: dict
    probe: bool
    name: str                       #: the object's, in the plan's contacts
    explore: bool = False           #: prefer a bank shot to a route (to learn the cushions)

    def solve(self):
        """Plan (in whichever thread): the GoalPlan, or the planner's exception."""
        return plan_goal_in_world(self.obj, self.striker, self.start, self.goal, self.model,
                                  self.world, probe=self.probe, explore=self.explore,
                                  name=self.name, **self.tolerances)


@dataclass
class _Pending:
    """A plan in the planner's hands, with what it was made for."""

    task: object
    strikes: int
    rest: object
    request: _PlanRequest
    future: object
    learnt: int                     #: shots learnt from when it was asked for


@dataclass
class _Reporting:
    """A strike sent, its plan's report (bounds, verdict) computed by the planner."""

    task: object
    goal_plan: object
    future: object


@dataclass(frozen=True)
class _Lesson:
    """What a finished strike teaches: a snapshot, so another thread may learn it."""

    experiment: object              #: _Experiment
    rest: object                    #: RestEstimate of the slide's end
    track: tuple                    #: the slide's (t, x, y, θ) samples
    restarts: int                   #: still runs left again (a bump)
    obj: object                     #: the configured object (its μ is the estimate's)
    max_speed: float
    error_model: ErrorModel         #: the configured per-strike errors

    def learn(self, estimator):
        """Fold the strike into ``estimator``: None when learnt, else the Rejection."""
        exp, rest = self.experiment, self.rest
        # The plan's slide played again, here and not when it was struck (a polygon's: ~50 ms)
        predicted = None if exp.shot is not None else progress_trajectory(exp.obj, exp.plan)
        rejection = _track_problem(exp, predicted, rest, self.restarts)
        if rejection is not None:
            learner = estimator if exp.shot is None else estimator.contacts
            if learner is not None:
                learner.reject(rejection)
            return rejection
        if exp.shot is not None:
            return estimator.learn_shot(exp.shot, exp.start, rest, self.error_model)
        obs = observe_slide(list(self.track), exp.start, rest, predicted)
        return estimator.update(self.obj, exp.start.pose, exp.plan.strike, obs,
                                self.max_speed, self.error_model)


@dataclass
class _Learning:
    """A lesson in the planner's hands, learnt on a snapshot of ``estimator``."""

    lesson: _Lesson
    estimator: TableEstimator
    revision: int                   #: the estimator's when the snapshot was taken
    snapshot: TableEstimator
    future: object


@dataclass
class _Experiment:
    """One strike in flight, kept until its slide ends so that it can be learnt from."""

    start: object                   #: RestEstimate before the strike
    plan: object
    obj: object                     #: the object it was planned for (None for a shot)
    shot: ShotRecord = None         #: a bank shot or carom, played again to learn contacts
    goal: Pose2D = None             #: where a shot sends the object


class GoalLogic:
    """
    See the module docstring; ``obj``, ``striker`` are the configured models.

    ``name`` is the object's (a task's ``subject``), ``pose_source`` where its poses come
    from (named when they stop).  ``estimator`` may be shared with the logics of other
    objects on the same table (:class:`TableGoals`): the surface and the striker are theirs.
    """

    def __init__(self, obj, striker, config: GoalConfig, strike, status, model=None, log=None,
                 estimator: TableEstimator = None, clock=None, name='puck',
                 pose_source='puck/pose', planner=None, wake=None, preparer=None):
        self.name, self.pose_source = name, pose_source
        #: where plans are computed: None here, at once; else an executor (``submit``), and
        #: ``wake()`` is called from its thread when a plan is done (the caller then steps)
        self.planner, self._wake = planner, wake or (lambda: None)
        #: where the models ahead are prepared (:meth:`_prepare`): None, nowhere (each plan
        #: computes what it needs); else an executor of its own, so that no plan queues
        #: behind a preparation
        self.preparer = preparer
        self._pending = None     #: _Pending plan in the planner's hands
        self._learning = None    #: _Learning: a finished strike learnt in the planner's hands
        #: _Reporting: the strike sent last, whose status waits for its plan's report
        self._reporting = None
        self._strike_cb, self._status_cb = strike, status
        #: reads the clock [s] when a strike is sent: a plan takes time, and the strike's
        #: clock starts when it leaves, not when the pose it was planned from arrived
        self._clock = clock
        self._model_cb = model or (lambda estimate: None)
        self._log = log or (lambda level, text: None)
        self.task = None
        self.last_pose_time = None
        self.latest_pose = None
        self._experiment = None
        self._last_step = self._resumed = -math.inf
        self.rest = RestDetector()
        self.estimator = None
        #: the table, the neighbours and the striker's body and reach (empty: free space)
        self.world = World()
        #: '' when the rest of the table is still, else why not (a plan waits for it):
        #: set by :class:`TableGoals`, which sees the other objects' poses
        self.elsewhere = _nothing_moves
        self.configure(obj, striker, config, estimator)

    # -- configuration -----------------------------------------------------------
    def configure(self, obj, striker, config: GoalConfig, estimator: TableEstimator = None):
        """Take new models and parameters (also at run time); keeps what was learnt."""
        self.base_obj = obj.warm_up()
        self.base_striker, self.config = striker, config
        if estimator is not None:
            self.estimator = estimator
        elif self.estimator is None:
            self.estimator = TableEstimator(obj.friction, striker.restitution, striker.friction)
        rest = self.rest
        rest.rest_speed, rest.radius = config.rest_speed, obj.radius
        self.refresh_models()

    def set_world(self, world: World):
        """Take the table, neighbours, striker radius and reach the next plans keep clear of."""
        self.world = world
        self.estimator.know_contacts(world)

    def on_neighbour(self, name, pose: Pose2D, body=None):
        """
        Take a neighbour's new pose; ``body`` adds one the world does not hold yet.

        A pose of a name the world does not hold, without a body, is ignored.
        """
        neighbours = dict(self.world.neighbours or {})
        if name in neighbours or body is not None:
            neighbours[name] = (neighbours[name][0] if name in neighbours else body, pose)
            self.world = replace(self.world, neighbours=neighbours)

    @property
    def engaged(self):
        """Whether the current goal has been struck, or a plan for it is being made."""
        task = self.task
        return task is not None and (task.strikes > 0 or self._pending is not None)

    @property
    def learning(self):
        """Whether strikes are learnt from."""
        return self.config.learn

    def refresh_models(self):
        """Plan with the estimator's current table (a shared estimator learnt elsewhere)."""
        cfg = self.config
        if self.learning:
            self.obj = self.base_obj.with_friction(self.estimator.surface_friction())
            self.striker = self.estimator.striker(self.base_striker.max_speed)
            self.model = self.estimator.error_model(cfg.error_model, cfg.confidence)
        else:
            self.obj, self.striker, self.model = self.base_obj, self.base_striker, cfg.error_model
        self._prepare()

    def _prepare(self):
        """
        Prepare the planning of every model the next plan may take, off the callback path.

        Done while the object lies still, on :attr:`preparer`, so that the next goal's first
        strike need not wait for it; it changes no plan, only when its work is done.  Failures
        are left to the plan, which reports them.
        """
        if self.preparer is not None:
            self.preparer.submit(functools.partial(_prepare_models, self.obj, self.striker,
                                                   self._models_ahead()))

    def _models_ahead(self):
        """
        Return the error models a plan from this object's next rest may take, likeliest first.

        A plan widens the direction error by its start pose's σ (:meth:`_planning_model`),
        which shrinks the longer the object rests: from the present rest's σ (or the precision
        plans wait for, :meth:`_precise`) down to none, then up to the most a plan waits with.
        """
        precise = self.config.position_tolerance / REST_PRECISION
        rest = self.rest.estimate() if self.rest.at_rest else None
        top = precise if rest is None else max(
            precise, rest.position_noise / math.sqrt(MAX_REST_SAMPLES))
        now = top if rest is None else min(rest.position_sigma, top)
        below = [now * 0.5 ** (i / 4) for i in range(64)]      # to 1/65536 of it: no turn
        above = [now * 2.0 ** (i / 4) for i in range(1, 64) if now * 2.0 ** (i / 4) < top]
        return list(dict.fromkeys(self._planning_model(rest, sigma)
                                  for sigma in below + above + [top]))

    # -- inputs ------------------------------------------------------------------
    def on_pose(self, t, pose: Pose2D):
        """Take a tracker sample that arrived at clock time ``t`` [s]."""
        self.last_pose_time, self.latest_pose = t, pose
        self.rest.add(t * self.config.time_scale, pose)
        self.step(t)

    def on_goal(self, t, goal_id, x, y, theta, why=''):
        """
        Take a goal that arrived at ``t``; return its task.  It preempts the current goal.

        Malformed (non-finite), out-of-workspace and unwrappable goals are
        rejected with a reason; the yaw is wrapped to (−π, π].  ``why`` (say, a goal
        struck again) leads its first status.
        """
        reason = goal_problem(x, y, theta)
        if reason:
            task = GoalTask(goal_id, None, t, GoalState.REJECTED, reason=reason,
                            subject=self.name)
            task.extra = {'goal_x': x, 'goal_y': y, 'goal_theta': theta}
            self._status_cb(task)
            return task
        previous = self.task
        self.task = GoalTask(goal_id, Pose2D(float(x), float(y), wrap_angle(theta)), t,
                             subject=self.name)
        if why:                    # said first: the goal may be struck at once
            self._set(self.task, GoalState.PLANNING, why)
        # Strike first when the puck is ready, report after: keeps goal-to-command latency low.
        self.step(t)
        if previous is not None and not previous.state.terminal:
            self._set(previous, GoalState.PREEMPTED, f'preempted by goal {goal_id}')
        if self.task.state is GoalState.PLANNING and self.task.strikes == 0:
            waiting = (f'waiting for the {self.name} pose' if self.last_pose_time is None
                       else self.elsewhere() or f'waiting for the {self.name} to be at rest')
            self._set(self.task, GoalState.PLANNING, waiting)
        return self.task

    def tick(self, t):
        """Advance timeouts without a new pose (call a few times per second)."""
        self.step(t)

    def on_refusal(self, t, key, text):
        """
        Take the striker's refusal of the strike in flight (``key``: the reason's name).

        The strike moved nothing: it is reported and planned again at once, without
        waiting for ``strike_timeout``; a refusal with no strike in flight is logged only.
        """
        task = self.task
        if task is None or task.state is not GoalState.STRIKING or self.rest.motion_seen:
            self._log('warn', f'striker refused a command ({key}): {text}')
            return
        self._no_motion(t, task, f'refused by the striker ({key}): {text}')
        self.step(t)

    # -- the machine ---------------------------------------------------------------
    def step(self, t):
        """Move the current goal as far as the observations allow; never raises."""
        try:
            self._step(t)
        except Exception as exc:  # noqa: B902 - a fault of ours ends the goal, never the node
            self._internal_error(exc)

    def _internal_error(self, exc):
        self._experiment = None
        trace, fault = _fault(exc)
        self._log('error', 'internal error: ' + trace)
        task = self.task
        if task is not None and not task.state.terminal:
            self._set(task, GoalState.FAILED, fault)

    def _step(self, t):
        if t - self._last_step > STALL:   # the planner itself was busy: poses are queued
            self._resumed = t
        self._last_step = t
        pending = self._reporting
        overdue = pending is not None and t - pending.task.strike_time > REPORT_WAIT
        if not self._collect_report(f'not in within {REPORT_WAIT:g} s' if overdue else ''):
            return   # the strike's status (with its report) goes first
        self._collect_lesson()
        self._finish_experiment(t)
        self._collect_plan(t)
        task = self.task
        if task is None or task.state.terminal:
            return
        cfg = self.config
        silent = self._pose_silence(t)
        if silent > cfg.pose_timeout:
            what = (f'no pose ever arrived on {self.pose_source}' if self.last_pose_time is None
                    else f'the {self.pose_source} stream fell silent')
            self._set(task, GoalState.FAILED,
                      f'{what} for {silent:.2f} s (planner.pose_timeout {cfg.pose_timeout} s)')
            return
        if task.state is GoalState.STRIKING:
            self._check_strike(t, task)
        elif task.state is GoalState.SLIDING:
            self._check_slide(t, task)
        if task.state is GoalState.PLANNING:
            self._plan_if_ready(t, task)

    def _pose_silence(self, t):
        """
        Clock seconds without a pose, from the goal's arrival at the earliest.

        Counted also from the end of the planner's own last stall: a planner
        that was busy has poses queued, and only an awake planner may blame them.
        """
        last = -math.inf if self.last_pose_time is None else self.last_pose_time
        return t - max(last, self.task.arrival, self._resumed)

    def _check_strike(self, t, task):
        if self.rest.motion_seen:
            self._set(task, GoalState.SLIDING, f'strike {task.strikes} moving the {self.name}')
            return
        if t - task.strike_time > self.config.strike_timeout:
            self._no_motion(t, task, '')

    def _no_motion(self, t, task, why):
        """Report that the strike in flight moved nothing, and plan again from where it was."""
        self._experiment = None
        task.no_motion.append((task.plan.strike, why))
        self.estimator.reject(Rejection.MOVED_NOTHING)
        # The puck lies where the plan started: only poses from now on find its rest again
        # (the strike's clock started at its send, so queued poses are older than this).
        self.rest.reset(t * self.config.time_scale)
        what = why or (f'moved nothing within {self.config.strike_timeout} s '
                       '(planner.strike_timeout)')
        self._set(task, GoalState.PLANNING, f'strike {task.strikes} {what}; planning again')

    def _check_slide(self, t, task):
        if self.rest.at_rest:
            task.pose = self.rest.estimate().pose
            task.state = GoalState.PLANNING   # evaluated right below, reported there
        elif t > task.deadline:
            self._experiment = None
            self._set(task, GoalState.FAILED,
                      f'the slide of strike {task.strikes} did not come to rest within '
                      f'{task.deadline - task.strike_time:.2f} s (predicted '
                      f'{task.plan.duration:.2f} s of physical time)')

    def _plan_if_ready(self, t, task):
        rest = self.rest.estimate() if self.rest.at_rest else None
        if rest is None or t - rest.last / self.config.time_scale > self.config.pose_timeout:
            return   # never plan from a moving puck or from an old pose
        if not self._precise(rest) or self._experiment is not None or self._learning is not None:
            return   # more still samples make the start pose precise; learn before planning
        if self.elsewhere() or self._pending is not None:
            return   # another object still slides (the world is not known yet), or planning
        task.pose = rest.pose
        cfg = self.config
        pos_err, ang_err = rest.pose.distance_to(task.goal), rest.pose.angle_error(task.goal)
        if pos_err <= cfg.position_tolerance and ang_err <= cfg.angle_tolerance:
            self._set(task, GoalState.SUCCEEDED,
                      f'within tolerance after {task.strikes} strike(s): '
                      f'{pos_err * 1000:.2f} mm, {ang_err:.4f} rad')
            return
        remaining = cfg.max_strikes - task.strikes
        if remaining <= 0:
            self._set(task, GoalState.FAILED,
                      f'not within tolerance after {task.strikes} strikes: '
                      f'{pos_err * 1000:.2f} mm, {ang_err:.4f} rad')
            return
        self._plan_and_strike(t, task, rest, remaining)

    def _precise(self, rest):
        """
        Whether the rest pose is known well enough to plan from.

        The start pose's error turns the impulse by ~σ/R and so moves the rest
        pose by ~σ d/R: a noisy tracker is averaged down to a fraction of the
        tolerance first (at 0.5 mm noise and 5 mm tolerance, ~40 samples), but
        never waited for longer than ``MAX_REST_WAIT``: the plan then takes the
        σ it has into its error model (:meth:`_planning_model`).
        """
        cfg = self.config
        return (rest.samples >= MAX_REST_SAMPLES
                or rest.last - rest.since >= MAX_REST_WAIT
                or (rest.position_sigma <= cfg.position_tolerance / REST_PRECISION
                    and rest.angle_sigma <= cfg.angle_tolerance / REST_PRECISION))

    def _planning_model(self, rest, position_sigma=None):
        """
        Return the error model to plan from ``rest`` with (its pose error turns the impulse).

        ``position_sigma`` [m] in place of the rest's own σ (see :meth:`_models_ahead`).
        """
        # The start pose's error moves the contact on the real rim: the impulse turns by ~σ/R.
        model = self.model
        sigmas = 1.0 if model.distribution == 'normal' else self.config.confidence
        sigma = rest.position_sigma if position_sigma is None else position_sigma
        turn = sigmas * sigma / self.obj.radius
        if turn > NEGLIGIBLE_TURN:
            direction = _round_up(math.hypot(model.direction_error, turn))
            model = replace(model, direction_error=min(direction, 1.0))
        return model

    def _plan_and_strike(self, t, task, rest, remaining):
        tolerances = {'position_tolerance': self.config.position_tolerance,
                      'angle_tolerance': self.config.angle_tolerance, 'max_strikes': remaining}
        world = (self.estimator.planning_world(self.world, self.config.confidence)
                 if self.learning else self.world)
        request = _PlanRequest(self.obj, self.striker, rest.pose, task.goal,
                               self._planning_model(rest), world, tolerances, self.learning,
                               self.name, self.learning and self.estimator.explores_cushions())
        if self.planner is None:
            self._take_plan(t, task, rest, request, request.solve)
            return
        future = self.planner.submit(request.solve)
        futures.wait([future], timeout=PLAN_WAIT)   # a quick plan is struck in this step
        if future.done():
            self._take_plan(t, task, rest, request, future.result)
            return
        self._pending = _Pending(task, task.strikes, rest, request, future, self._shots_learnt())
        future.add_done_callback(lambda _: self._wake())

    def _collect_plan(self, t):
        """
        Take a plan the planner has finished, unless the world it was made for has gone.

        Stale (and so planned again, from what is known now): another goal, a strike since, a
        new model, the object no longer at rest where the plan started (by more than the noise
        of its estimate, or a tenth of the tolerance), another object sliding, or a neighbour
        moved by half the margin the clearance keeps.
        """
        pending = self._pending
        if pending is None or not pending.future.done():
            return
        self._pending = None
        task, request = self.task, pending.request
        if task is not pending.task or task.state is not GoalState.PLANNING \
                or task.strikes != pending.strikes or self.obj is not request.obj \
                or self.striker is not request.striker or self.elsewhere() \
                or self._moved_since(request.start) or _world_moved(request.world, self.world) \
                or pending.learnt != self._shots_learnt():
            pending.future.exception()   # retrieved: a stale plan's failure is no fault
            return
        self._take_plan(t, task, pending.rest, request, pending.future.result)

    def _shots_learnt(self):
        """Return how many shots the contacts were learnt from (a plan made before is stale)."""
        contacts = self.estimator.contacts
        return 0 if contacts is None else contacts.updates

    def _moved_since(self, start):
        """Whether the object is no longer at rest at ``start`` (beyond its estimate's noise)."""
        if not self.rest.at_rest:
            return True
        now = self.rest.estimate()
        near = max(3.0 * now.position_sigma, 0.1 * self.config.position_tolerance)
        turn = max(3.0 * now.angle_sigma, 0.1 * self.config.angle_tolerance)
        return now.pose.distance_to(start) > near or now.pose.angle_error(start) > turn

    def _take_plan(self, t, task, rest, request, solve):
        """Strike the first strike of the plan ``solve()`` gives, or end the goal with why not."""
        first = GoalState.REJECTED if task.strikes == 0 else GoalState.FAILED
        try:
            goal_plan = solve()
        except Blocked as exc:
            self._set(task, first, f'blocked: {exc}')
            return
        except InfeasibleStrike as exc:
            self._set(task, first, f'unreachable: {exc}')
            return
        except (ValueError, ArithmeticError) as exc:   # report, never crash the node
            self._set(task, first, f'cannot plan: {exc}')
            return
        plan = goal_plan.strikes[0]
        if not plan.strike.speed <= self.base_striker.max_speed:   # never exceed the limit
            self._set(task, GoalState.FAILED,
                      f'internal: strike speed {plan.strike.speed:.3f} m/s above max_speed')
            return
        repeated = _repeats(plan.strike, task.no_motion)
        if repeated is not None:
            self._set(task, GoalState.FAILED,
                      f'strike {task.strikes + 1} would repeat a strike that moved nothing '
                      f'twice: {repeated or "no motion within planner.strike_timeout"}')
            return
        sent = t if self._clock is None else self._clock()   # planning took time
        task.plan, task.bounds, task.verdict = plan, None, None
        task.planned_strikes = task.strikes + len(goal_plan.strikes)
        task.strikes += 1
        task.strike_time = sent
        scale = self.config.time_scale
        task.deadline = sent + (SLIDE_BOUND_FACTOR * plan.duration) / scale \
            + SLIDE_BOUND_MARGIN + self.config.strike_timeout
        # Struck first: what follows takes time, and is needed only once poses arrive (this
        # step ends before the next pose is taken).
        self._strike_cb(StrikeCommand(task.id, plan))
        # Kept to be learnt from once the slide ends: a free slide's progress along its planned
        # path times it; a bank shot or a carom is played again to learn its contacts.
        if self.learning:
            self._experiment = (_Experiment(rest, plan, self.obj) if goal_plan.slides_free
                                else self._shot_experiment(rest, plan, request, task.goal))
        self.rest.reset(sent * scale, reference=rest.pose)
        task.state = GoalState.STRIKING   # said once the report is in (:meth:`_report`)
        task.reason = f'strike {task.strikes} of {task.planned_strikes} planned'
        self._report(task, goal_plan)

    def _report(self, task, goal_plan):
        """
        Report the strike just sent, with its plan's report (error bounds, verdict).

        The report was left out of the strike's path: the planner computes it now (a quick
        one is reported in this step), and the goal moves on once it is in.
        """
        if self.planner is None or goal_plan.reported:
            self._striking(task, goal_plan, None)
            return
        future = self.planner.submit(goal_plan.resolve)
        futures.wait([future], timeout=PLAN_WAIT)
        self._reporting = _Reporting(task, goal_plan, future)
        if not self._collect_report():
            future.add_done_callback(lambda _: self._wake())

    def _collect_report(self, drop=''):
        """
        Publish the strike's status once its report is in; whether none is awaited now.

        ``drop``: why the status cannot wait (another status of the goal is due): it goes
        out now, without the report if that is not in yet.
        """
        pending = self._reporting
        if pending is None:
            return True
        if not (drop or pending.future.done()):
            return False
        self._reporting = None
        self._striking(pending.task, pending.goal_plan, pending.future, drop)
        return True

    def _striking(self, task, goal_plan, future, drop=''):
        """Say that ``task`` is STRIKING, with its plan's report where it is in."""
        note = ''
        try:
            if future is None:
                goal_plan.resolve()
            elif not future.done():
                note = f' (error report left out: {drop})'
            else:
                future.result()
            if not note:
                task.bounds, task.verdict = goal_plan.bounds, goal_plan.verdict
        except (InfeasibleStrike, ValueError, ArithmeticError) as exc:   # the strike stands
            note = f' (no error report: {exc})'
        except Exception as exc:  # noqa: B902 - a fault of ours in the report: the strike stands
            trace, fault = _fault(exc)
            self._log('error', 'internal error in the report of a plan: ' + trace)
            note = f' (no error report: {fault})'
        task.reason += note
        self._status_cb(task)

    def _shot_experiment(self, rest, plan, request, goal):
        """Return the experiment of a shot (None if its cue is no longer known)."""
        struck = plan.contacts[0][0]
        own = {self.name: (request.obj, request.start)}
        if struck != self.name:
            cue = (request.world.neighbours or {}).get(struck)
            if cue is None:
                return None
            own = {struck: cue, **own}   # the cue first, as the carom was solved
        shot = ShotRecord(request.world, own, struck, self.name, request.striker, plan.strike,
                          plan.contacts)
        return _Experiment(rest, plan, None, shot, goal)

    def _finish_experiment(self, t):
        """
        Learn from a strike whose slide has ended (whichever goal it served).

        With a planner, on its thread (a planar object's learning takes 0.2–0.8 s of slides):
        the lesson is learnt on a snapshot of the estimator, taken once it is done
        (:meth:`_collect_lesson`); the next plan waits for it.
        """
        exp = self._experiment
        if exp is None or not (self.rest.motion_seen and self.rest.at_rest):
            return
        rest = self.rest.estimate()
        if rest.last - rest.since < LEARN_AFTER:
            return   # a hand that bumps the object just after it stops shows as a restart
        self._experiment = None
        lesson = _Lesson(exp, rest, tuple(self.rest.track), self.rest.restarts, self.base_obj,
                         self.base_striker.max_speed, self.config.error_model)
        if self.planner is None:
            self._learnt(lesson.learn(self.estimator))
        else:
            self._learn_elsewhere(lesson)

    def _learn_elsewhere(self, lesson):
        snapshot = self.estimator.snapshot()
        future = self.planner.submit(functools.partial(lesson.learn, snapshot))
        self._learning = _Learning(lesson, self.estimator, self.estimator.revision, snapshot,
                                   future)
        future.add_done_callback(lambda _: self._wake())

    def _collect_lesson(self):
        """
        Take a lesson the planner has learnt, unless the estimator changed meanwhile.

        Learnt again from the estimator as it is now when another object's lesson (or a
        strike that moved nothing) changed it since the snapshot; dropped, and said, when
        new parameters replaced the estimator.
        """
        pending = self._learning
        if pending is None or not pending.future.done():
            return
        self._learning = None
        if self.estimator is not pending.estimator:
            pending.future.exception()   # retrieved: the estimator it was for is gone
            self._log('warn', 'strike outcome not learnt from: the parameters changed '
                              'while it was learnt')
            return
        if self.estimator.revision != pending.revision:
            pending.future.exception()
            self._learn_elsewhere(pending.lesson)
            return
        rejection = pending.future.result()
        self.estimator.adopt(pending.snapshot)
        self._learnt(rejection)

    def _learnt(self, rejection):
        """Plan with what a lesson taught (None), or say why it taught nothing."""
        if rejection is None:
            self.refresh_models()
        else:
            self._log('warn', f'strike outcome not learnt from ({rejection.value}): '
                              f'{rejection.description}; model estimate unchanged')
        self._model_cb(self.estimator.estimate())

    def _set(self, task, state, reason):
        pending = self._reporting
        if pending is not None and pending.task is task:   # its strike is said first
            self._collect_report(drop=f'{state.value} before it was in')
        task.state, task.reason = state, reason
        self._status_cb(task)


def _nothing_moves():
    return ''


def _fault(exc):
    """Return (the traceback, 'internal error: <type>: <message>') of a fault of ours."""
    return (''.join(traceback.format_exception(type(exc), exc, exc.__traceback__)),
            f'internal error: {type(exc).__name__}: {exc}')


def _prepare_models(obj, striker, models):
    """Prepare the planning of ``obj`` under each of ``models`` (see ``GoalLogic._prepare``)."""
    for model in models:
        try:
            prepare_plans(obj, striker, model)
        except (ValueError, ArithmeticError):   # the plan under it will say why
            continue


def _world_moved(planned: World, now: World):
    """Whether a neighbour has moved by half the clearance margin since ``planned``."""
    if planned is now:
        return False
    before, after = planned.neighbours or {}, now.neighbours or {}
    if set(before) != set(after):
        return True
    limit = 0.5 * now.margin
    return any(before[n][1].distance_to(after[n][1]) > limit for n in before)


def _track_problem(exp, predicted, rest, restarts):
    """
    Why the track of a finished slide is not one slide of the planned strike, or None.

    A rest within the noise of the start, where the plan moved the object well beyond it,
    moved nothing (tracker outliers in a row passed for motion, or a refused strike); a
    track that stopped and moved again was bumped (a slide decelerates monotonically and
    never restarts).  ``predicted``: the plan's slide as progress along its chord (None for a
    shot).
    """
    start, pose = exp.start, rest.pose
    near = STILL_SIGMAS * math.hypot(start.position_sigma, rest.position_sigma) + 5e-4
    turn = STILL_SIGMAS * math.hypot(start.angle_sigma, rest.angle_sigma) + 5e-3
    if predicted is None:          # a shot: it sends the object to its goal
        planned = (start.pose.distance_to(exp.goal) > 3.0 * near
                   or start.pose.angle_error(exp.goal) > 3.0 * turn)
    else:
        planned = (float(predicted.x[-1]) > 3.0 * near
                   or abs(float(predicted.theta[-1])) > 3.0 * turn)
    still = start.pose.distance_to(pose) <= near and start.pose.angle_error(pose) <= turn
    if planned and still:
        return Rejection.MOVED_NOTHING
    if restarts:
        return Rejection.BUMP
    return None


def _repeats(strike, no_motion):
    """
    Why ``strike`` would be the third try of a strike that moved nothing twice, else None.

    ``no_motion``: [(strike, why)] of the goal.  One retry is allowed (a refusal can
    be passing: a late stamp); the same refusal twice is the striker's final word.
    """
    tol_position, tol_speed = SAME_STRIKE
    same = [why for other, why in no_motion
            if math.dist(strike.contact, other.contact) <= tol_position
            and math.dist(strike.velocity, other.velocity)
            <= tol_speed * max(strike.speed, other.speed)]
    return same[-1] if len(same) >= 2 else None


def _round_up(value):
    """
    Round ``value`` > 0 up to the E12 series (at most 22 % wider).

    A wider error model is still a valid one; a few distinct models let the
    re-planning policy's constants (:mod:`mechanics.policy`) come from its cache.
    """
    decade = 10.0 ** math.floor(math.log10(value))
    return next(m * decade for m in E12 if m * decade >= value)


def goal_problem(x, y, theta, what='goal'):
    """Return why a ``what`` pose (x, y [m], θ [rad]) cannot be accepted, or '' when it can."""
    values = {'x': x, 'y': y, 'theta': theta}
    for name, value in values.items():
        if not math.isfinite(value):
            return f'malformed {what}: {name} must be finite; got {value!r}'
    for name in ('x', 'y'):
        if abs(values[name]) > WORKSPACE_LIMIT:
            return (f'{what} {name} = {values[name]:.6g} m is outside the workspace '
                    f'(|{name}| ≤ {WORKSPACE_LIMIT:g} m)')
    if abs(theta) > ANGLE_LIMIT:
        return (f'{what} theta = {theta:.6g} rad is too large to wrap to (−π, π] meaningfully '
                f'(|theta| ≤ {ANGLE_LIMIT:g} rad; float spacing there is '
                f'{math.ulp(theta):.3g} rad)')
    return ''
