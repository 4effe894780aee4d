"""
Benchmark: planar (non-symmetric) slides and inverse slides vs a user's solve_ivp shooting.

Prints medians measured in this run, beside the straightforward approach (scipy solve_ivp on
the body-frame equations with a regularised friction, and scipy.optimize.root shooting on
it), with the accuracy of both against a tight reference; then closed-loop multi-strike
planning over random goals (optional argument: the number of goals, default 30), where
each re-plan may end with one strike that lands within a quarter of the tolerance.  Targets
(issue 11): slide median ≤ 2 ms, solve_inverse median ≤ 20 ms, round trip ≤ 1e-9 m; absolute
times on a shared machine, so the ratios to the baseline in the same run say more.  Last, the
slides a cold first plan integrates (issue 19's first plan ≤ 20 ms rests on their count).
    python benchmarks/bench_planar.py [goals]
"""
from __future__ import annotations

import cProfile
import math
import pstats
import random
import statistics
import sys
import time

from impulse_ros.mechanics import Pose2D
from impulse_ros.mechanics.planar import inverse
from impulse_ros.mechanics.planar.chain import strike_table
from impulse_ros.mechanics.planar.impact import planar_impact_at
from impulse_ros.mechanics.planar.object import PlanarObject
from impulse_ros.mechanics.planar.plan import plan_planar_strikes
from impulse_ros.mechanics.striker import InfeasibleStrike, Striker
import numpy as np
from scipy import optimize
from scipy.integrate import solve_ivp

BOX = [(-0.06, -0.02), (0.06, -0.02), (0.06, 0.02), (-0.06, 0.02)]
SLIDE_TARGET, INVERSE_TARGET, ROUND_TRIP_TARGET = 2.0, 20.0, 1e-9   # [ms], [ms], [m]
FIRST_PLAN_TARGET = 20.0    #: [ms] a first plan's median (issue 19)
TWISTS = [(1.0, 0.2, 3.0), (0.5, 0.0, 20.0), (1.0, 0.0, 0.5), (0.5, 0.1, -5.0), (0.3, 0.0, 15.0)]
GOALS = [(0.3, 0.05, 1.0), (0.2, -0.1, -2.0), (0.05, 0.02, 3.0), (0.15, 0.1, -0.3)]


def _forget(obj):
    """Forget ``obj``'s remembered slides and inverse roots: the next call starts cold."""
    obj.recent_slides.clear()
    obj.recent_roots.clear()


def random_goal(rng):
    """Return (start, goal) Pose2D: the goal 0.1–0.5 m away in any direction, any yaw."""
    d, h = rng.uniform(0.1, 0.5), rng.uniform(-math.pi, math.pi)
    pose = Pose2D(0.0, 0.0, rng.uniform(-math.pi, math.pi))
    return pose, Pose2D(d * math.cos(h), d * math.sin(h), rng.uniform(-math.pi, math.pi))


def _median_ms(fn, repeat, obj=None):
    """Median [ms] of ``repeat`` calls, ``obj``'s remembered slides and roots forgotten first."""
    times = []
    for _ in range(repeat):
        if obj is not None:
            _forget(obj)
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def baseline_slide(obj, vx, vy, omega, reg=1e-6, rtol=1e-8):
    """Slide as a user would: solve_ivp (LSODA) on the physical equations, regularised."""
    mug = obj.friction * obj.gravity
    kind_pts = obj.points           # None for a polygon (a continuum: the exact wrench)

    def wrench(u, v, w):
        if kind_pts is None:
            fx, fy, tz = obj.wrench(u, v, w)
            return fx / (obj.mass * mug), fy / (obj.mass * mug), tz / (obj.mass * mug)
        ux = u - w * kind_pts[:, 1]
        uy = v + w * kind_pts[:, 0]
        n = np.sqrt(ux * ux + uy * uy + reg * reg)
        ex, ey = ux / n, uy / n
        wt = obj.weights
        return (-np.sum(wt * ex), -np.sum(wt * ey),
                -np.sum(wt * (kind_pts[:, 0] * ey - kind_pts[:, 1] * ex)))

    def rhs(t, s):
        fx, fy, tz = wrench(s[3], s[4], s[5])
        c, sn = math.cos(s[2]), math.sin(s[2])
        return [c * s[3] - sn * s[4], sn * s[3] + c * s[4], s[5],
                mug * fx + s[5] * s[4], mug * fy - s[5] * s[3], obj.mass * mug * tz / obj.inertia]
    lam0 = math.sqrt(vx * vx + vy * vy + (obj.rho * omega) ** 2)

    def rest(t, s):
        return math.sqrt(s[3] ** 2 + s[4] ** 2 + (obj.rho * s[5]) ** 2) - 1e-6 * lam0
    rest.terminal = True
    sol = solve_ivp(rhs, (0, 4 * lam0 / mug), [0, 0, 0, vx, vy, omega], method='LSODA',
                    rtol=rtol, atol=1e-12, events=rest)
    return sol.y[:3, -1]


def baseline_inverse(obj, goal, guess):
    """scipy.optimize.root (hybr) shooting on :func:`baseline_slide`."""
    sol = optimize.root(lambda u: baseline_slide(obj, *u) - np.array(goal), guess, tol=1e-10)
    return sol.x


def _play(obj, striker, pose, strike, scale=1.0):
    """Forward impact (Routh) and slide of a world strike: the rest pose (Pose2D)."""
    vx, vy = strike.velocity
    tw = planar_impact_at(obj, striker, pose, strike.contact, strike.heading,
                          (scale * vx, scale * vy))[:3]
    x, y, th = obj.slide(*tw)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return Pose2D(pose.x + c * x - s * y, pose.y + s * x + c * y, pose.theta + th)


def planning(obj, name, goals=30, noise=0.0, seed=1):
    """Run a closed loop over random goals 0.1–0.5 m away, any yaw: plan, strike, re-plan."""
    striker = Striker(0.3, 0.5, 3.0)
    t0 = time.perf_counter()
    strike_table(obj, striker.friction).feasible(striker)
    build = (time.perf_counter() - t0) * 1e3
    rng = random.Random(seed)
    ok, first, replan, strikes, legs = 0, [], [], [], []
    for _ in range(goals):
        pose, goal = random_goal(rng)
        used = 0
        while used < 8:
            if pose.distance_to(goal) < 2e-3 and \
                    abs(math.remainder(pose.theta - goal.theta, 2 * math.pi)) < 0.02:
                break
            tp = time.perf_counter()
            try:
                plans = plan_planar_strikes(obj, striker, pose, goal, max_strikes=4,
                                            tolerance=(2e-3, 0.02))
            except InfeasibleStrike:
                break
            (replan if used else first).append(time.perf_counter() - tp)
            if not used:
                legs.append(len(plans))
            pose = _play(obj, striker, pose, plans[0].strike,
                         1.0 + noise * rng.uniform(-1.0, 1.0))
            used += 1
        ok += pose.distance_to(goal) < 2e-3 and \
            abs(math.remainder(pose.theta - goal.theta, 2 * math.pi)) < 0.02
        strikes.append(used)
    print(f'{name} closed loop (striker speed error ±{100 * noise:.0f} %): {ok}/{goals} goals '
          f'within 2 mm / 0.02 rad; planned strikes mean {statistics.mean(legs):.2f} '
          f'(max {max(legs)}), strikes played mean {statistics.mean(strikes):.2f} '
          f'(max {max(strikes)}); first plan median {1e3 * statistics.median(first):.0f} ms '
          f'(max {1e3 * max(first):.0f}), re-plan median '
          f'{1e3 * statistics.median(replan or [0.0]):.0f} ms; strike table {build:.0f} ms '
          f'(once per object)')


def first_plan_floor(obj, name, slide_ms, goals=30, seed=1):
    """
    Print the slides a cold first plan integrates and their share of its time (cProfile).

    The goals are :func:`planning`'s (:func:`random_goal`); each plan starts with nothing
    remembered.  A first plan within FIRST_PLAN_TARGET would need slides of the target over
    that count each, beside ``slide_ms``, this run's median slide at the default tolerance.
    """
    striker = Striker(0.3, 0.5, 3.0)
    rng = random.Random(seed)
    counts, legs, share = [], [], []
    for _ in range(goals):
        pose, goal = random_goal(rng)
        _forget(obj)
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        prof.enable()
        try:
            legs.append(len(plan_planar_strikes(obj, striker, pose, goal, max_strikes=4,
                                                tolerance=(2e-3, 0.02))))
        except InfeasibleStrike:
            legs.append(0)
        finally:
            prof.disable()
        spent = time.perf_counter() - t0
        rows = [v for (f, _, fn), v in pstats.Stats(prof).stats.items()
                if fn == '_slide' and f.endswith('slide.py')]
        counts.append(sum(v[1] for v in rows))
        share.append(sum(v[3] for v in rows) / spent)
    one = [c for c, k in zip(counts, legs) if k == 1]
    more = [c for c, k in zip(counts, legs) if k > 1]
    med = statistics.median(counts)
    print(f'{name} cold first plans ({len(one)} of one strike, {len(more)} of more): '
          f'{med:.0f} slides at the median ({statistics.median(one or [0]):.0f} for one '
          f'strike, {statistics.median(more or [0]):.0f} for more), '
          f'{100 * statistics.median(share):.0f} % of the time in them (profiled); a first '
          f'plan of {FIRST_PLAN_TARGET:g} ms would need slides of {FIRST_PLAN_TARGET / med:.2f} '
          f'ms (median slide here {slide_ms:.2f} ms)')


def main():
    t0 = time.perf_counter()
    box = PlanarObject.polygon(BOX, 0.2)
    box.table
    box.equivalent_disc()
    built = (time.perf_counter() - t0) * 1e3
    print(f'box: far-field wrench table (its series; cells as they are met) + equivalent disc '
          f'built in {built:.0f} ms (table max error {box.table.max_error:.1e}, every cell)')
    bar = PlanarObject.barbell(0.2, 0.12, 0.3)
    bar.equivalent_disc()
    ok, slide_ms = True, {}
    for name, obj in (('barbell 0.3', bar), ('box 0.12x0.04', box)):
        ours = [_median_ms(lambda tw=tw: obj.slide(*tw), 15, obj) for tw in TWISTS]
        base = [_median_ms(lambda tw=tw: baseline_slide(obj, *tw), 2) for tw in TWISTS[:3]]
        # Ours agrees with converged references to ~1e-9 (test/test_planar_slide.py), so the
        # difference measures the baseline's own error (regulariser 1e-6 m/s, rtol 1e-8).
        err_base = []
        for tw in TWISTS[:3]:
            got = np.array(obj.slide(*tw))
            scale = max(math.hypot(got[0], got[1]), 1e-3)
            err_base.append(np.max(np.abs(baseline_slide(obj, *tw) - got)) / scale)
        mo, mb = statistics.median(ours), statistics.median(base)
        print(f'{name}: slide median {mo:.2f} ms (max {max(ours):.2f}); solve_ivp baseline '
              f'{mb:.1f} ms; ratio {mb / mo:.0f}x; baseline differs from ours by '
              f'{max(err_base):.1e} (relative)')
        inv = [_median_ms(lambda g=g: obj.solve_inverse(*g), 3, obj) for g in GOALS]
        rt = max(max(abs(a - b) for a, b in zip(obj.slide(*obj.solve_inverse(*g))[:2], g[:2]))
                 for g in GOALS)
        g = GOALS[0]
        guess = inverse.guess(obj, math.hypot(g[0], g[1]), math.atan2(g[1], g[0]), g[2])
        guess = [guess[0], guess[1], guess[2] / obj.rho]
        tb = time.perf_counter()
        sol = baseline_inverse(obj, g, guess)
        tb = (time.perf_counter() - tb) * 1e3
        mi = statistics.median(inv)
        print(f'{name}: solve_inverse median {mi:.1f} ms (max {max(inv):.1f}), round trip '
              f'{rt:.1e} m; root+solve_ivp baseline {tb:.0f} ms (one goal, residual '
              f'{np.max(np.abs(obj.slide(*sol) - np.array(g))):.1e}); ratio {tb / mi:.0f}x')
        ok &= mo <= SLIDE_TARGET and mi <= INVERSE_TARGET and rt <= ROUND_TRIP_TARGET
        slide_ms[name] = mo
    print(f'targets (issue 11: slide median ≤ {SLIDE_TARGET:g} ms, solve_inverse median ≤ '
          f'{INVERSE_TARGET:g} ms, round trip ≤ {ROUND_TRIP_TARGET:g}): '
          f'{"met" if ok else "NOT met (absolute times: judge them by the ratios under load)"}')
    for name, obj in (('barbell 0.3', bar), ('box 0.12x0.04', box)):
        planning(obj, name, goals=int(sys.argv[1]) if len(sys.argv) > 1 else 30)
        planning(obj, name, goals=int(sys.argv[1]) if len(sys.argv) > 1 else 30, noise=0.03)
        first_plan_floor(obj, name, slide_ms[name])
    return 0 if ok else 1


if __name__ == '__main__':
    raise SystemExit(main())
