"""
One step of the Dormand–Prince 8(5,3) Runge–Kutta method (DOP853), with its error estimate.

Coefficients of E. Hairer, S. P. Nørsett, G. Wanner, "Solving Ordinary Differential
Equations I", 2nd ed., Springer 1993, §II.10, as in Hairer's ``dop853.f`` (stages 1–12; the
dense-output stages are not needed here).  A step of size h from (t, y) with k0 = f(t, y)
costs 11 evaluations of f and returns the 8th-order solution y1, f(t + h, y1) (first-same-as-
last: the next step's k0) and the two embedded error estimates per component

    ε5 = Σ_j E5_j k_j,        ε3 = Σ_j E3_j k_j,

which :func:`error_norm` combines into Hairer's error measure
err = h Σ(ε5/sc)² / √((Σ(ε5/sc)² + 0.01 Σ(ε3/sc)²) n) (a step is accepted when err ≤ 1; the
local error is O(h⁸)).  This is the estimate of ``scipy.integrate.DOP853`` too.

Why it is written out.  The planar slide (:mod:`.slide`) integrates 7 or 8 scalar states with
a pure-Python right-hand side; :func:`step_function` unrolls one step for n components into
straight-line float arithmetic (compiled once per n), which avoids ~40 µs of small-array
overhead per step.
"""
from __future__ import annotations

import math

__all__ = ['A', 'B', 'C', 'E3', 'E5', 'ORDER', 'error_norm', 'step', 'step_function']

#: Order of the propagated solution (the error estimate is of the embedded 5th/3rd orders).
ORDER = 8

#: Nodes c_i of the stages 0–11.
C = (0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
     0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6,
     0.8571428571428571, 1.0)
#: Runge–Kutta matrix, rows {stage j: a_ij} (zeros left out).
A = (
    {},
    {0: 0.05260015195876773},
    {0: 0.0197250569845379, 1: 0.0591751709536137},
    {0: 0.02958758547680685, 2: 0.08876275643042054},
    {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    {0: 0.03709200011850479, 3: 0.17038392571223998, 4: 0.10726203044637328,
     5: -0.015319437748624402, 6: 0.008273789163814023},
    {0: 0.6241109587160757, 3: -3.3608926294469414, 4: -0.868219346841726,
     5: 27.59209969944671, 6: 20.154067550477894, 7: -43.48988418106996},
    {0: 0.47766253643826434, 3: -2.4881146199716677, 4: -0.590290826836843,
     5: 21.230051448181193, 6: 15.279233632882423, 7: -33.28821096898486,
     8: -0.020331201708508627},
    {0: -0.9371424300859873, 3: 5.186372428844064, 4: 1.0914373489967295,
     5: -8.149787010746927, 6: -18.52006565999696, 7: 22.739487099350505,
     8: 2.4936055526796523, 9: -3.0467644718982196},
    {0: 2.273310147516538, 3: -10.53449546673725, 4: -2.0008720582248625,
     5: -17.9589318631188, 6: 27.94888452941996, 7: -2.8589982771350235,
     8: -8.87285693353063, 9: 12.360567175794303, 10: 0.6433927460157636},
)
#: 8th-order weights b_j.
B = {0: 0.054293734116568765, 5: 4.450312892752409, 6: 1.8915178993145003,
     7: -5.801203960010585, 8: 0.3111643669578199, 9: -0.1521609496625161,
     10: 0.20136540080403034, 11: 0.04471061572777259}
#: 5th-order error estimator (dop853.f ER terms).
E5 = {0: 0.01312004499419488, 5: -1.2251564463762044, 6: -0.4957589496572502,
      7: 1.6643771824549864, 8: -0.35032884874997366, 9: 0.3341791187130175,
      10: 0.08192320648511571, 11: -0.022355307863886294}
#: 3rd-order error estimator (dop853.f: b − BHH, with BHH the 3rd-order weights).
E3 = {0: -0.18980075407240762, 5: 4.450312892752409, 6: 1.8915178993145003,
      7: -5.801203960010585, 8: -0.4226823213237919, 9: -0.1521609496625161,
      10: 0.20136540080403034, 11: 0.02265179219836082}

# Compiled steps per number of components: a pure memo of functions of the constants above.
_COMPILED = {}


def _source(n):
    """Python source of the unrolled step for n components (see :func:`step_function`)."""
    comp = range(n)

    def comb(coef, m):
        return ' + '.join(f'{c!r} * k{j}_{m}' for j, c in coef.items())
    lines = ['def step(rhs, t, y, k0, h):',
             f'    {", ".join(f"y_{m}" for m in comp)}, = y',
             f'    {", ".join(f"k0_{m}" for m in comp)}, = k0']
    for i in range(1, 12):
        args = ', '.join(f'y_{m} + h * ({comb(A[i], m)})' for m in comp)
        lines.append(f'    {", ".join(f"k{i}_{m}" for m in comp)}, = '
                     f'rhs(t + {C[i]!r} * h, [{args}])')
    lines.append(f'    y1 = [{", ".join(f"y_{m} + h * ({comb(B, m)})" for m in comp)}]')
    lines.append('    return (y1, rhs(t + h, y1), '
                 f'[{", ".join(comb(E5, m) for m in comp)}], '
                 f'[{", ".join(comb(E3, m) for m in comp)}])')
    return '\n'.join(lines)


def step_function(n):
    """
    Return ``step(rhs, t, y, k0, h)``: one DOP853 step for n components, unrolled.

    ``rhs(t, y)`` returns f as a sequence of n floats; ``y`` and ``k0 = rhs(t, y)`` are
    sequences of n floats, ``h`` the step.  The step returns (y1, f(t + h, y1), ε5, ε3) as
    lists (module docstring).  Built once per n (straight-line float arithmetic).
    """
    n = int(n)
    if n < 1:
        raise ValueError(f'n must be ≥ 1; got {n}')
    fn = _COMPILED.get(n)
    if fn is None:
        scope = {}
        exec(compile(_source(n), '<dop853>', 'exec'), scope)  # noqa: S102 - fixed source
        fn = _COMPILED[n] = scope['step']
    return fn


def step(rhs, t, y, k0, h):
    """Take one DOP853 step of any length of ``y`` (:func:`step_function` of ``len(y)``)."""
    return step_function(len(y))(rhs, t, y, k0, h)


def error_norm(e5, e3, scale, h):
    """
    Return Hairer's error measure of a step (accept it when ≤ 1).

    ``e5``, ``e3``: the step's estimates (:func:`step`); ``scale``: the per-component error
    scale sc_m (for scipy's norm, atol + rtol · max(|y0_m|, |y1_m|)); ``h``: the step.
    """
    s5 = s3 = 0.0
    for a, b, sc in zip(e5, e3, scale):
        s5 += (a / sc) ** 2
        s3 += (b / sc) ** 2
    return 0.0 if s5 == 0.0 else abs(h) * s5 / math.sqrt((s5 + 0.01 * s3) * len(scale))
