"""
The striker driver's gate: pair the two halves of a strike command and refuse unsafe ones.

A strike arrives as a contact pose (position on the rim, yaw of the inward
normal) and a striker velocity with the same stamp.  A real striker must not
act on a command that is stale, from the future, replayed, in another frame,
faster than its limit, geometrically inconsistent or half missing, so each is
refused with a reason and counted; a refused command never moves the puck.
One command is one count: a refused half takes its partner (the other half of
its stamp, pending or arriving within the timeout) with it, uncounted, and so
does a half that expired unpaired.
Times and stamps are integer nanoseconds on the sim's clock (a float second resolves
only ~240 ns today: two stamps 50 ns apart must not pair or pass as one).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
import math

from ..mechanics.geometry import wrap

__all__ = ['CommandGate', 'Refusal', 'StrikeRequest']

USED_STAMPS = 4096          #: live stamps remembered against replays (more is a flood)
NS = 1_000_000_000
PURE_YAW_TOLERANCE = 1e-3   #: largest |q.x|, |q.y| of a planar orientation
UNIT_TOLERANCE = 1e-2       #: largest ||q| − 1|


@dataclass(frozen=True)
class StrikeRequest:
    """A paired, vetted strike command (world frame)."""

    stamp: int                #: [ns]
    contact: tuple            #: (x, y) [m]
    normal_yaw: float         #: [rad] yaw of the inward contact normal
    velocity: tuple           #: (vx, vy) [m/s]

    @property
    def speed(self):
        """Striker speed [m/s]."""
        return math.hypot(*self.velocity)


@dataclass(frozen=True)
class Refusal:
    """Why a command was refused: a short key (counted), one line for people, its stamp."""

    key: str
    text: str
    stamp: int = None         #: [ns] of the refused command; None when not known


class CommandGate:
    """
    Pair strike halves by stamp and vet them; see the module docstring.

    ``frame_id``: the only frame accepted; ``max_speed`` [m/s]; ``timeout``
    [s]: largest age (and lead) of a stamp, and the longest a half waits for
    its partner; ``orientation_tolerance`` [rad]: largest disagreement of the
    pose's yaw with the contact normal.
    """

    def __init__(self, frame_id, max_speed, timeout, orientation_tolerance):
        self.frame_id, self.max_speed = frame_id, max_speed
        self.timeout, self.orientation_tolerance = timeout, orientation_tolerance
        self.counts = Counter()
        self.partners_dropped = 0   #: halves taken with a refused partner (not counted)
        self._pending = {'pose': {}, 'vel': {}}
        self._used = {}
        self._refused = {}          #: stamp → (when refused [ns], kind of the refused half)

    def offer_pose(self, now, stamp, frame_id, contact, quaternion, normal):
        """
        Take a strike pose; return (StrikeRequest or None, [Refusal]).

        ``quaternion`` is (x, y, z, w); ``normal(contact)`` gives the yaw [rad] of
        the object's inward normal at the contact now (None when the contact
        is not on its boundary: the physics refuses that, with the distance).
        """
        values = tuple(contact) + tuple(quaternion)
        problem = self._common(now, stamp, frame_id, values, 'pose')
        if problem is None:
            problem = self._orientation(quaternion, normal(contact))
        return self._pair(now, stamp, 'pose', (tuple(contact), quaternion), problem)

    def offer_velocity(self, now, stamp, frame_id, linear, angular):
        """Take a striker velocity (linear, angular 3-vectors); return as :meth:`offer_pose`."""
        values = tuple(linear) + tuple(angular)
        problem = self._common(now, stamp, frame_id, values, 'vel')
        if problem is None and (abs(linear[2]) > 1e-6 or any(abs(w) > 1e-6 for w in angular)):
            problem = Refusal('malformed', 'striker velocity must be planar (linear.z and '
                                           f'angular all 0); got linear.z {linear[2]:.3g}, '
                                           f'angular {tuple(angular)}')
        speed = math.hypot(linear[0], linear[1])
        if problem is None and not speed <= self.max_speed:
            problem = Refusal('speed', f'striker speed {speed:.4g} m/s is above '
                                       f'striker.max_speed {self.max_speed:g} m/s')
        return self._pair(now, stamp, 'vel', (linear[0], linear[1]), problem)

    @property
    def _timeout_ns(self):
        return int(self.timeout * NS)

    def expire(self, now):
        """Refuse halves whose partner has not arrived within the timeout (``now`` [ns])."""
        out = []
        for kind, pending in self._pending.items():
            late = [s for s, (arrived, _) in pending.items()
                    if now - arrived > self._timeout_ns]
            for stamp in late:
                del pending[stamp]
                self._remember(stamp, now)
                self._mark_refused(stamp, now, kind)   # a partner arriving now goes with it
                other = 'cmd_vel' if kind == 'pose' else 'strike_pose'
                out.append(self._count(Refusal(
                    'unpaired', f'{self._name(kind)} of stamp {stamp / NS:.3f} s had no '
                                f'{other} within {self.timeout:g} s', stamp)))
        return out

    # -- rules ---------------------------------------------------------------------
    def _common(self, now, stamp, frame_id, values, kind):
        if not all(math.isfinite(v) for v in values):
            return Refusal('malformed', f'{self._name(kind)} has a non-finite field')
        if frame_id != self.frame_id:
            return Refusal('frame', f'{self._name(kind)} frame_id {frame_id!r} is not '
                                    f'{self.frame_id!r}')
        if now - stamp > self._timeout_ns:
            return Refusal('stale', f'{self._name(kind)} stamp is {(now - stamp) / NS:.3f} s old '
                                    f'(sim.command_timeout {self.timeout:g} s)')
        if stamp - now > self._timeout_ns:
            return Refusal('future', f'{self._name(kind)} stamp is {(stamp - now) / NS:.3f} s in '
                                     'the '
                                     f'future (sim.command_timeout {self.timeout:g} s)')
        if stamp in self._used or stamp in self._pending[kind]:
            return Refusal('replay', f'{self._name(kind)} stamp {stamp / NS:.9f} s was already '
                                     'used')
        self._forget_stale(now)
        if len(self._used) >= USED_STAMPS:
            return Refusal('flood', f'more than {USED_STAMPS} commands within '
                                    f'±{self.timeout:g} s: refused until they age out')
        return None

    def _orientation(self, quaternion, normal):
        qx, qy, qz, qw = quaternion
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if abs(norm - 1.0) > UNIT_TOLERANCE or max(abs(qx), abs(qy)) > PURE_YAW_TOLERANCE * norm:
            return Refusal('orientation', 'strike_pose orientation must be a unit yaw '
                                          f'quaternion; got ({qx:.3g}, {qy:.3g}, {qz:.3g}, '
                                          f'{qw:.3g})')
        if normal is None:
            return None
        yaw = 2.0 * math.atan2(qz, qw)
        off = abs(wrap(yaw - normal))
        if off > self.orientation_tolerance:
            return Refusal('orientation', f'strike_pose yaw {yaw:.3f} rad disagrees with the '
                                          f'contact normal {normal:.3f} rad by {off:.3f} rad '
                                          f'(sim.orientation_tolerance '
                                          f'{self.orientation_tolerance:g} rad)')
        return None

    # -- pairing ---------------------------------------------------------------------
    def _pair(self, now, stamp, kind, payload, problem):
        other = 'vel' if kind == 'pose' else 'pose'
        if self._taken_with_partner(now, stamp, kind):
            return None, []
        if problem is not None:
            refusal = self._count(Refusal(problem.key, problem.text, stamp))
            duplicate = problem.key == 'replay' and stamp in self._pending[kind]
            if not duplicate:   # (a duplicate of a pending half leaves the command be)
                if self._pending[other].pop(stamp, None) is not None:
                    self.partners_dropped += 1     # its partner goes too, uncounted
                else:
                    self._mark_refused(stamp, now, kind)   # and so does a later one
            if problem.key not in ('replay', 'flood', 'stale', 'future'):
                self._remember(stamp, now)
            return None, [refusal]
        if stamp not in self._pending[other]:
            self._pending[kind][stamp] = (now, payload)
            return None, []
        _, partner = self._pending[other].pop(stamp)
        self._remember(stamp, now)
        pose_half, velocity = (payload, partner) if kind == 'pose' else (partner, payload)
        contact, quaternion = pose_half
        yaw = 2.0 * math.atan2(quaternion[2], quaternion[3])
        return StrikeRequest(stamp, contact, yaw, tuple(velocity)), []

    def _taken_with_partner(self, now, stamp, kind):
        """Whether this half's partner was refused (or expired) lately: it goes uncounted."""
        entry = self._refused.get(stamp)
        if entry is None or now - entry[0] > self._timeout_ns or entry[1] == kind:
            return False
        del self._refused[stamp]   # the command is complete: a third half is judged anew
        self.partners_dropped += 1
        return True

    def _mark_refused(self, stamp, now, kind):
        """
        Remember a refused half for its partner (bounded as the replay memory is).

        Kept in arrival order, so forgetting those older than the timeout is O(1) each.
        """
        refused = self._refused
        while refused:
            oldest = next(iter(refused))
            if now - refused[oldest][0] <= self._timeout_ns:
                break
            del refused[oldest]
        refused.pop(stamp, None)
        if len(refused) < USED_STAMPS:   # (beyond, in a flood, a partner is counted)
            refused[stamp] = (now, kind)

    def accept(self):
        """Count a paired command that was executed."""
        self.counts['accepted'] += 1

    def refuse(self, key, text, stamp=None):
        """Count a refusal found after pairing (by the physics) of ``stamp``; returns it."""
        return self._count(Refusal(key, text, stamp))

    def _remember(self, stamp, now):
        self._used[stamp] = now

    def _forget_stale(self, now):
        """Forget stamps by age: one older than the timeout is refused as stale anyway."""
        for stamp in [s for s in self._used if now - s > self._timeout_ns]:
            del self._used[stamp]

    def _count(self, refusal):
        self.counts[refusal.key] += 1
        return refusal

    @staticmethod
    def _name(kind):
        return 'strike_pose' if kind == 'pose' else 'cmd_vel'
