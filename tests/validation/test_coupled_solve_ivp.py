r"""The coupled flexible girder and payload against solve_ivp on separately derived equations.

Source of the reference: Lagrange's equations derived here with sympy from the energies

    T = ½∫ρA ẇ² dx + ½m_c(ẋ_c² + Ẇ²) + ½m_p[(d/dt(x_c + l sinθ))² + (d/dt(W + l cosθ))²]
    V = ½∫EI w''² dx − m_c g W − m_p g (W + l cosθ),     W = w(x_c(t), t),

with ``w = Σ sin(iπx/L) q_i`` (N = 3), the beam integrals done by sympy and the trolley on a
prescribed path whose acceleration is written below from the profile definitions (the paper's
constant, ramp and half-sine curves) and integrated for x_c and ẋ_c with the rest of the
state. For ``mass`` the payload rides rigidly with the trolley (``l = 0``, no θ). The rope
tension and the wheel load are taken from Newton's second law on the payload and on the
trolley, with the accelerations of the sympy kinematics:

    T = m_p (g cosθ − a_p · (sinθ, cosθ)),     P = m_c (g − Ẅ) + T cosθ.

The initial girder is the sympy equations' own equilibrium at the release: q̇ = 0, q̈ = 0 with
the trolley at rest. scipy's DOP853 (rtol 1e-10, atol 1e-13) integrates each interval between
the motion's breakpoints. Nothing here calls the package's equations.

The case couples strongly both ways: a light, flexible 10 m girder (m_b = 250 kg, EI =
2.5e6 N m², 80 mm static deflection, loaded fundamental about 11 rad/s, ζ = 2 % in every mode)
carries a 1000 kg payload on a 1 m cable released at θ₀ = 0.25 rad and moved 3 m in 4 s
(t_a = 1 s). The swing reaches 0.70 rad, the wheel load changes by 60 % of the weight (at twice
the swing frequency, 6.3 rad/s, close to the girder's), and the girder's acceleration under the
trolley reaches 0.38 g, which changes the swing's effective gravity as much.

Tolerances: Newmark's average-acceleration rule is second order (Hughes, *The Finite Element
Method*, §9.1), so the package's error against the reference must fall about 4 times when dt is
halved; a wrong or missing coupling term would leave an error that does not fall (dropping the
payload's inertia from the wheel load, i.e. the ``force`` model, or dropping Ẅ from the swing
equation both fail). Each output's error at dt = 1 ms, relative to its largest value (for the
wheel load and the rope tension, to their largest change from the static value), is below the
stated tolerance (twice the largest measured value), and falls by at least 3.5 at dt = 0.5 ms
(measured 3.99 to 4.02).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from sympy.simplify.fu import TR8

import cranedyn

N = 3
L, RHO_A, EI = 10.0, 50.0, 2.5e6  # m, kg/m, N m²: a light, flexible girder
M_C, M_P, CABLE, G = 100.0, 1000.0, 1.0, 9.81
ZETA = 0.02  # modal damping ratio of every mode
THETA0 = 0.25  # rad, released from rest
START, DISTANCE, V_MAX, T_A = 3.5, 3.0, 1.0, 1.0  # m, m, m/s, s
DURATION = 4.5  # s: the move ends at 2 t_a + t_c = 4 s
E_STEEL = 2.06e11  # only the product EI and ρA enter


# -- the trolley's prescribed acceleration, from the profile definitions -------------------------
def acceleration(profile: str, t: float) -> float:
    """a(t) (m/s²) of the symmetric move: accelerate for t_a, cruise, decelerate (mirror)."""
    t_c = DISTANCE / V_MAX - T_A
    a0 = V_MAX / T_A
    if t < T_A:
        tau, sign = t, 1.0
    elif t < T_A + t_c:
        return 0.0
    elif t < 2 * T_A + t_c:
        tau, sign = t - T_A - t_c, -1.0
    else:
        return 0.0
    if profile == "constant":
        return sign * a0
    if profile == "ramp":
        return sign * 4 * a0 * (tau / T_A if tau < T_A / 2 else 1 - tau / T_A)
    return sign * np.pi / 2 * a0 * np.sin(np.pi * tau / T_A)  # sine


def breakpoints(profile: str) -> list[float]:
    t_c = DISTANCE / V_MAX - T_A
    points = [0.0, T_A, T_A + t_c, 2 * T_A + t_c, DURATION]
    if profile == "ramp":
        points += [T_A / 2, T_A + t_c + T_A / 2]
    return sorted(points)


# -- Lagrange's equations, derived by sympy ------------------------------------------------------
@functools.cache
def equations(swing: bool):
    """Numerical functions of the sympy-derived equations for the girder with (``swing``) or
    without the swinging payload.

    Returns ``(solve_acc, outputs, n, q0)``: ``solve_acc(state, x, v, a)`` gives the
    accelerations of the n unknowns (q, [θ]) for ``state = [u, u̇, ...]``;
    ``outputs(state, acc, x, v, a)`` the physical outputs (midspan, under-trolley, θ, wheel
    load, rope tension); ``q0`` the girder's equilibrium at the release."""
    n = N + 1 if swing else N
    u, ud, udd = (sp.symbols(f"{name}0:{n}", real=True) for name in ("u", "ud", "udd"))
    x, v, a, xs = sp.symbols("X V A x", real=True)  # trolley position, speed, acceleration

    def dt(expr):
        """Total time derivative along the motion (the trolley's path is prescribed)."""
        out = sum(sp.diff(expr, c) * r for c, r in zip((*u, *ud), (*ud, *udd), strict=True))
        return out + sp.diff(expr, x) * v + sp.diff(expr, v) * a

    q = u[:N]
    theta = u[N] if swing else sp.Integer(0)
    length = sp.Float(CABLE) if swing else sp.Integer(0)
    span = sp.Integer(int(L))
    shapes = [sp.sin(i * sp.pi * xs / span) for i in range(1, N + 1)]
    # ½∫ρA ẇ² dx and ½∫EI w''² dx: sympy integrates each product of shapes (turned into sums
    # of cosines first, which it integrates at once)
    mass_ij = [[sp.integrate(TR8(si * sj), (xs, 0, span)) for sj in shapes] for si in shapes]
    curv = [sp.diff(si, xs, 2) for si in shapes]
    stiff_ij = [[sp.integrate(TR8(ci * cj), (xs, 0, span)) for cj in curv] for ci in curv]
    beam_t = sum(RHO_A / 2 * mass_ij[i][j] * ud[i] * ud[j] for i in range(N) for j in range(N))
    beam_v = sum(EI / 2 * stiff_ij[i][j] * q[i] * q[j] for i in range(N) for j in range(N))
    big_w = sum(si.subs(xs, x) * qi for si, qi in zip(shapes, q, strict=True))  # W = w(x_c)
    px, py = x + length * sp.sin(theta), big_w + length * sp.cos(theta)  # payload (y down)
    kinetic = beam_t + M_C / 2 * (v**2 + dt(big_w) ** 2) + M_P / 2 * (dt(px) ** 2 + dt(py) ** 2)
    potential = beam_v - M_C * G * big_w - M_P * G * py
    lag = kinetic - potential
    # modal damping as the generalised force −2ζω_i m_i q̇_i, ω_i² = K_ii / M_ii of the above
    damping = [
        -2 * ZETA * sp.sqrt(EI * stiff_ij[i][i] / (RHO_A * mass_ij[i][i])) * RHO_A
        * mass_ij[i][i] * ud[i]
        for i in range(N)
    ] + ([0] if swing else [])  # fmt: skip
    eqs = [sp.expand(dt(sp.diff(lag, ud[k])) - sp.diff(lag, u[k]) - damping[k]) for k in range(n)]
    mass, rhs = sp.linear_eq_to_matrix(eqs, list(udd))
    args = (*u, *ud, x, v, a)
    # scalar math for the ODE's right-hand side (called ~10⁴ times), numpy for batches
    system = [list(mass), list(rhs)]
    system_f = sp.lambdify(args, system, "math", cse=True)
    batch_f = sp.lambdify(args, system, "numpy", cse=True)

    def solve_acc(state, xv, vv, av):
        """ü for one state, or for a batch (state of shape (2n + 2, k), x, v, a of (k,))."""
        values = (*state[:n], *state[n : 2 * n], xv, vv, av)
        if np.ndim(xv) == 0:
            matrix, right = system_f(*values)
            return np.linalg.solve(np.reshape(matrix, (n, n)), right)
        k = np.shape(xv)[0]
        matrix, right = (
            np.stack([np.broadcast_to(np.asarray(e, float), (k,)) for e in part], axis=-1)
            for part in batch_f(*values)
        )
        return np.linalg.solve(matrix.reshape(k, n, n), right[..., None])[..., 0].T

    # Outputs from Newton's law with the sympy kinematics.
    acc_w, acc_px, acc_py = dt(dt(big_w)), dt(dt(px)), dt(dt(py))
    tension = M_P * (G * sp.cos(theta) - (acc_px * sp.sin(theta) + acc_py * sp.cos(theta)))
    wheel = M_C * (G - acc_w) + tension * sp.cos(theta)
    midspan = big_w.subs(x, span / 2)
    out_f = sp.lambdify(
        (*u, *ud, *udd, x, v, a), [midspan, big_w, theta, wheel, tension], "numpy", cse=True
    )

    def outputs(state, acc, xv, vv, av):
        """The five outputs, shape (5, k), for a batch of k states."""
        values = out_f(*state[:n], *state[n : 2 * n], *acc, xv, vv, av)
        return np.stack([np.broadcast_to(np.asarray(e, float), np.shape(xv)) for e in values])

    # The release: trolley at rest (v = a = 0), girder still (q̇ = q̈ = 0), payload at θ₀ from
    # rest: the girder equations are then linear in q and θ̈; solve them for the equilibrium.
    release = {v: 0, a: 0, x: START, **dict.fromkeys(ud, 0), **dict.fromkeys(udd[:N], 0)}
    if swing:
        release[u[N]] = THETA0
    unknowns = list(q) + ([udd[N]] if swing else [])
    static = sp.solve([e.subs(release) for e in eqs], unknowns, dict=True)[0]
    q0 = np.array([float(static[s]) for s in q])
    return solve_acc, outputs, n, q0


@functools.cache
def solution(profile: str, swing: bool) -> list:
    """The solve_ivp solution, one dense solution per interval between breakpoints:
    ``[(lo, hi, sol), ...]``."""
    solve_acc, _, n, q0 = equations(swing)
    state = np.concatenate([q0, [THETA0] if swing else [], np.zeros(n), [START, 0.0]])
    pieces = []
    edges = breakpoints(profile)
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        # inside an interval a(t) is smooth: take it from the interval's interior at its ends
        def rhs(t, y, lo=lo, hi=hi):
            a = acceleration(profile, min(max(t, lo + 1e-12), hi - 1e-12))
            return np.concatenate([y[n : 2 * n], solve_acc(y, y[-2], y[-1], a), [y[-1], a]])

        sol = solve_ivp(
            rhs, (lo, hi), state, method="DOP853", rtol=1e-10, atol=1e-13, dense_output=True
        )
        assert sol.success, sol.message
        pieces.append((lo, hi, sol))
        state = sol.y[:, -1]
    return pieces


def reference(profile: str, swing: bool, times) -> np.ndarray:
    """The outputs (5, len(times)) of the solve_ivp solution at ``times``; at a breakpoint the
    left limit (the end of the step before, as the package's rows), at t = 0 the right one."""
    solve_acc, outputs, _, _ = equations(swing)
    times = np.asarray(times)
    out = np.empty((5, len(times)))
    for lo, hi, sol in solution(profile, swing):
        inside = ((times > lo) | ((times == 0.0) & (lo == 0.0))) & (times <= hi)
        y = sol.sol(times[inside])
        a = np.array([acceleration(profile, t - 1e-12 if t > 0 else 0.0) for t in times[inside]])
        out[:, inside] = outputs(y, solve_acc(y, y[-2], y[-1], a), y[-2], y[-1], a)
    return out


def scenario(profile: str, model: str, dt: float) -> cranedyn.Scenario:
    return cranedyn.load_scenario(
        {
            "girder": {
                "length": L,
                "youngs_modulus": E_STEEL,
                "density": 7850.0,
                "area": RHO_A / 7850.0,
                "second_moment": EI / E_STEEL,
                "damping_ratio": ZETA,
            },
            "trolley": {"mass": M_C},
            "payload": {
                "mass": M_P,
                "cable_length": CABLE,
                "initial_angle": THETA0 if model == "pendulum" else 0.0,
            },
            "motion": {
                "profile": profile,
                "start": START,
                "max_speed": V_MAX,
                "accel_time": T_A,
                "distance": DISTANCE,
            },
            "simulation": {
                "model": model,
                "modes": N,
                "dt": dt,
                "duration": DURATION,
                "gravity": G,
                "initial_girder": "static",
            },
        }
    )


OUTPUTS = ("midspan_deflection", "trolley_deflection", "swing_angle", "wheel_load", "rope_tension")
STATIC = {"wheel_load": (M_C + M_P) * G, "rope_tension": M_P * G}


def errors(profile: str, model: str, dt: float) -> dict[str, float]:
    """Largest error of each output over the run, relative to its largest value (to its
    largest change from static for the loads)."""
    result = cranedyn.simulate(scenario(profile, model, dt))
    ref = reference(profile, model == "pendulum", result.time)
    out = {}
    for k, name in enumerate(OUTPUTS):
        if name == "swing_angle" and model != "pendulum":
            continue
        scale = np.max(np.abs(ref[k] - STATIC.get(name, 0.0)))
        out[name] = float(np.max(np.abs(result[name] - ref[k])) / scale)
    return out


#: tolerance of each output at dt = 1 ms: twice the largest error measured over the three
#: profiles (pendulum: midspan 2.5e-5, under-trolley 2.4e-5, θ 8.8e-6, wheel load 1.6e-4,
#: rope tension 1.6e-4; mass: 7.5e-7, 6.8e-7, and 4.6e-4 for both loads); every error fell by
#: 3.99 to 4.02 at dt = 0.5 ms
TOLERANCE = {
    "pendulum": {
        "midspan_deflection": 5e-5,
        "trolley_deflection": 5e-5,
        "swing_angle": 2e-5,
        "wheel_load": 3e-4,
        "rope_tension": 3e-4,
    },
    "mass": {
        "midspan_deflection": 1.5e-6,
        "trolley_deflection": 1.5e-6,
        "wheel_load": 1e-3,
        "rope_tension": 1e-3,
    },
}


@pytest.mark.slow
@pytest.mark.parametrize("model", ["pendulum", "mass"])
@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_every_output_converges_to_the_lagrange_solution(profile, model):
    coarse = errors(profile, model, 1e-3)
    fine = errors(profile, model, 5e-4)
    for name, tol in TOLERANCE[model].items():
        assert coarse[name] < tol, (name, coarse[name])
        # second order: a modelling difference would not fall with dt
        assert coarse[name] / fine[name] > 3.5, (name, coarse[name], fine[name])


def test_the_case_couples_strongly_both_ways():
    """The girder's acceleration under the trolley is a sizeable part of g, and the swing
    changes the wheel load by a sizeable part of the weight: both couplings are exercised."""
    times = np.linspace(0.0, DURATION, 1501)
    with_swing = reference("sine", True, times)
    wheel_change = np.max(np.abs(with_swing[3] - (M_C + M_P) * G)) / ((M_C + M_P) * G)
    assert wheel_change > 0.3  # measured 0.60
    # the swing's effective gravity g − Ẅ: recover Ẅ from P = m_c(g − Ẅ) + T cosθ
    w_dd = G - (with_swing[3] - with_swing[4] * np.cos(with_swing[2])) / M_C
    assert np.max(np.abs(w_dd)) > 0.2 * G  # measured 0.38 g
    assert np.max(np.abs(with_swing[2])) > 0.5  # a large swing: 0.70 rad
