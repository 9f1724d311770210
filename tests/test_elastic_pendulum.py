"""The elastic_pendulum model: payload on an axial rope spring (stretch s and swing θ)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import cranedyn
from cranedyn.model.crane import ElasticPendulum, build_model
from cranedyn.model.girder import ModalGirder
from cranedyn.motion import trolley_motion
from cranedyn.solve.reference import integrate
from cranedyn.solve.simulate import prepare

N_SYM = 2  # modes of the symbolic derivation


def reference(scenario):
    """The readable reference integrator (the compiled kernel is checked against it)."""
    return scenario.replace({"simulation.integrator": "reference"})


@pytest.fixture(scope="module")
def lagrange():
    """Lagrange's equations of the elastic rope model, derived with sympy for N = 2 modes.

    Returns a function ``(acc, u, vel, x, v, a) -> R`` of the equations
    ``d/dt ∂L/∂u̇ − ∂L/∂u + ∂D/∂u̇ = 0`` for the parameters of ``PARAMS``.
    """
    t = sp.symbols("t")
    m_b, m_c, m_p, l0, g, k, c, zeta, L = sp.symbols("m_b m_c m_p l0 g k c zeta L", positive=True)
    om = sp.symbols(f"omega1:{N_SYM + 1}", positive=True)
    xc = sp.Function("x_c")(t)
    q = [sp.Function(f"q{i}")(t) for i in range(1, N_SYM + 1)]
    s = sp.Function("s")(t)
    th = sp.Function("theta")(t)
    phi = [sp.sin((i + 1) * sp.pi * xc / L) for i in range(N_SYM)]
    w = sum(p_ * q_ for p_, q_ in zip(phi, q, strict=True))
    rho = l0 + s
    xp, zp = xc + rho * sp.sin(th), w + rho * sp.cos(th)  # payload, z downward
    kinetic = (
        sum(m_b * qi.diff(t) ** 2 for qi in q) / 2
        + m_c * (xc.diff(t) ** 2 + w.diff(t) ** 2) / 2
        + m_p * (xp.diff(t) ** 2 + zp.diff(t) ** 2) / 2
    )
    potential = (
        sum(m_b * o**2 * qi**2 for o, qi in zip(om, q, strict=True)) / 2
        - m_c * g * w
        - m_p * g * zp
        + k * s**2 / 2
    )
    dissipation = (
        sum(m_b * zeta * o * qi.diff(t) ** 2 for o, qi in zip(om, q, strict=True))
        + c * s.diff(t) ** 2 / 2
    )
    lag = kinetic - potential
    coords = [*q, s, th]
    eqs = [lag.diff(u.diff(t)).diff(t) - lag.diff(u) + dissipation.diff(u.diff(t)) for u in coords]
    # Replace the functions of time by plain symbols.
    uu = sp.symbols(f"u0:{N_SYM + 2}")
    vv = sp.symbols(f"v0:{N_SYM + 2}")
    aa = sp.symbols(f"a0:{N_SYM + 2}")
    X, V, A = sp.symbols("X V A")
    subs = {}
    for u, v_s, a_s in zip(coords, vv, aa, strict=True):
        subs[u.diff(t, 2)] = a_s
        subs[u.diff(t)] = v_s
    subs[xc.diff(t, 2)] = A
    subs[xc.diff(t)] = V
    eqs = [e.subs(subs) for e in eqs]
    eqs = [e.subs({u: u_s for u, u_s in zip(coords, uu, strict=True)}).subs(xc, X) for e in eqs]
    values = {
        m_b: PARAMS["m_b"], m_c: PARAMS["m_c"], m_p: PARAMS["m_p"], l0: PARAMS["l"],
        g: PARAMS["g"], k: PARAMS["k"], c: PARAMS["c"], zeta: PARAMS["zeta"], L: PARAMS["L"],
    }  # fmt: skip
    values.update({o: val for o, val in zip(om, PARAMS["omega"], strict=True)})
    eqs = [e.subs(values) for e in eqs]
    fn = sp.lambdify([aa, uu, vv, X, V, A], eqs, "numpy")
    # The equations are affine in the accelerations: R = M(u) ü + f(u, u̇, t).
    mass = sp.Matrix(eqs).jacobian(sp.Matrix(aa))
    rest = sp.Matrix(eqs).subs({a_s: 0 for a_s in aa})
    mass_fn = sp.lambdify([uu, X], mass, "numpy")
    rest_fn = sp.lambdify([uu, vv, X, V, A], rest, "numpy")

    def residual(acc, u, vel, x, v, a):
        return np.array(fn(acc, u, vel, x, v, a), dtype=float)

    residual.mass = lambda u, x: np.array(mass_fn(u, x), dtype=float)
    residual.rest = lambda u, vel, x, v, a: np.array(rest_fn(u, vel, x, v, a), float).ravel()
    return residual


# A small girder with the modal mass and frequencies of the parameter set below.
_GIRDER = ModalGirder(length=12.0, flexural_rigidity=4.0e8, mass_per_length=900.0, modes=N_SYM)
PARAMS = {
    "L": _GIRDER.length,
    "m_b": _GIRDER.modal_mass,
    "omega": tuple(_GIRDER.omega),
    "m_c": 2500.0,
    "m_p": 6000.0,
    "l": 4.0,
    "g": 9.81,
    "k": 3.0e6,
    "c": 4.0e3,
    "zeta": 0.02,
}


def _model():
    girder = ModalGirder(
        PARAMS["L"], _GIRDER.flexural_rigidity, _GIRDER.mass_per_length, N_SYM, PARAMS["zeta"]
    )
    return ElasticPendulum(
        girder, PARAMS["m_c"], PARAMS["m_p"], PARAMS["l"], PARAMS["g"], PARAMS["k"], PARAMS["c"]
    )


def test_residual_matches_symbolic_lagrange_equations(lagrange):
    model = _model()
    rng = np.random.default_rng(7)
    for _ in range(5):
        acc, u, vel = (rng.normal(scale=0.3, size=N_SYM + 2) for _ in range(3))
        u[N_SYM] *= 0.1  # stretch (m)
        x, v, a = rng.uniform(0.5, 11.5), rng.normal(), rng.normal()
        point = model.load_point(x, v, a, True)
        np.testing.assert_allclose(
            model.residual(acc, u, vel, point), lagrange(acc, u, vel, x, v, a), rtol=1e-10,
            atol=1e-8 * PARAMS["k"],
        )  # fmt: skip


def test_jacobians_match_finite_differences():
    model = _model()
    rng = np.random.default_rng(3)
    acc, u, vel = (rng.normal(scale=0.2, size=N_SYM + 2) for _ in range(3))
    point = model.load_point(5.0, 0.7, -0.4, True)
    analytic = model.jacobians(acc, u, vel, point)
    h = 1e-6
    for which, jac in zip((0, 2, 1), analytic, strict=True):  # ∂/∂ü, ∂/∂u̇, ∂/∂u
        numeric = np.empty_like(jac)
        for j in range(N_SYM + 2):
            args = [acc.copy(), u.copy(), vel.copy()]
            args[which][j] += h
            up = model.residual(*args, point)
            args[which][j] -= 2 * h
            numeric[:, j] = (up - model.residual(*args, point)) / (2 * h)
        np.testing.assert_allclose(jac, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())
    assert np.allclose(analytic[0], analytic[0].T)  # the scaled rows give a symmetric mass


def _small_scenario(**changes):
    data = {
        "girder": {
            "length": PARAMS["L"], "youngs_modulus": 2.0e11, "density": 7850.0,
            "area": _GIRDER.mass_per_length / 7850.0, "second_moment": 4.0e8 / 2.0e11,
            "damping_ratio": PARAMS["zeta"],
        },
        "trolley": {"mass": PARAMS["m_c"]},
        "payload": {
            "mass": PARAMS["m_p"], "cable_length": PARAMS["l"], "rope_stiffness": PARAMS["k"],
            "rope_damping": PARAMS["c"],
        },
        "motion": {
            "profile": "sine", "start": 2.0, "max_speed": 1.0, "accel_time": 1.5,
            "distance": 6.0,
        },
        "simulation": {
            "model": "elastic_pendulum", "modes": N_SYM, "dt": 0.004, "duration": 4.0,
            "gravity": PARAMS["g"], "integrator": "reference",
        },
    }  # fmt: skip
    return cranedyn.load_scenario(data).replace(changes)


def test_static_initial_state_includes_rope_stretch():
    scenario = _small_scenario(**{"payload.initial_angle": 0.0})
    model, drive, u0, v0, _, _ = prepare(scenario)
    stretch = PARAMS["m_p"] * PARAMS["g"] / PARAMS["k"]
    assert u0[N_SYM] == pytest.approx(stretch, rel=1e-12)
    # At rest on the span the state is an equilibrium: zero acceleration everywhere.
    point = model.load_point(float(drive.x[0]), 0.0, 0.0, True)
    r = model.residual(np.zeros(model.n_dof), u0, v0, point)
    assert np.abs(r).max() <= 1e-9 * PARAMS["m_p"] * PARAMS["g"]


def test_against_solve_ivp_on_the_symbolic_equations(lagrange):
    """Newmark converges at second order to the RK solution of the sympy equations."""
    scenario = _small_scenario(**{"payload.initial_angle": 0.05})
    model, _, u0, v0, _, _ = prepare(scenario)
    motion = trolley_motion(scenario)
    n = model.n_dof

    def rhs(t, y):
        k = motion.evaluate(np.array([t]), side=+1)
        x, v, a = float(k.x[0]), float(k.v[0]), float(k.a[0])
        u, vel = y[:n], y[n:]
        acc = np.linalg.solve(lagrange.mass(u, x), -lagrange.rest(u, vel, x, v, a))
        return np.concatenate([vel, acc])

    t_end = scenario.simulation.duration
    edges = np.union1d(motion.breakpoints[motion.breakpoints < t_end], [t_end])
    y = np.concatenate([u0, v0])
    exact = {}
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):  # restart at every breakpoint
        sol = solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=1e-10, atol=1e-12)
        y = sol.y[:, -1]
        exact[hi] = y
    errors = []
    for dt in (0.004, 0.002):
        # The compiled kernel, for speed: it equals the reference to round-off (tested below).
        result = cranedyn.simulate(
            scenario.replace({"simulation.dt": dt, "simulation.integrator": "kernel"})
        )
        k = np.argmin(np.abs(result.time - t_end))
        theta_err = abs(result.swing_angle[k] - exact[t_end][n - 1])
        tension = PARAMS["k"] * exact[t_end][N_SYM] + PARAMS["c"] * exact[t_end][n + N_SYM]
        tension_err = abs(result.rope_tension[k] - tension) / tension
        errors.append((theta_err, tension_err))
    (th1, te1), (th2, te2) = errors
    # Newmark's average-acceleration rule is second order (Hughes, §9.1): the errors must fall
    # about fourfold from dt = 4 ms to 2 ms; an error that does not fall would be a difference
    # in the equations. The bounds are five times the errors measured at 2 ms (1.9e-7 rad,
    # 2.1e-6 of the tension), room for round-off differences between machines.
    assert 3.0 < th1 / th2 < 5.0 and 3.0 < te1 / te2 < 5.0
    assert th2 < 1e-6 and te2 < 1e-5


def test_bouncing_frequency_on_rigid_girder():
    # On a (nearly) rigid girder the payload bounces at √(k/m_p) (a mass on a spring).
    at_rest = {"profile": "table", "times": [0.0, 10.0], "positions": [6.0, 6.0]}
    scenario = cranedyn.load_scenario({**_small_scenario().to_dict(), "motion": at_rest})
    scenario = scenario.replace({"girder.youngs_modulus": 2.0e17, "simulation.modes": 1})
    model, drive, u0, v0, settings, _ = prepare(
        scenario.replace({"simulation.dt": 0.001, "simulation.duration": 1.5})
    )
    damped = ElasticPendulum(
        model.girder, PARAMS["m_c"], PARAMS["m_p"], PARAMS["l"], PARAMS["g"], PARAMS["k"], 0.0
    )
    u0 = u0.copy()
    static = u0[1]
    u0[1] += 0.01  # pull the payload down 1 cm and let go
    traj = integrate(damped, drive, u0, v0, settings)
    y = traj.u[:, 1] - static
    crossings = drive.t[1:][(y[:-1] > 0) & (y[1:] <= 0)]
    measured = 2 * np.pi / np.mean(np.diff(crossings))
    expected = math.sqrt(PARAMS["k"] / PARAMS["m_p"])
    # Newmark's period error (ω dt)² / 12 ≈ 4e-5 here.
    assert measured == pytest.approx(expected, rel=1e-3)


def test_stiff_rope_tends_to_pendulum():
    base = _small_scenario(
        **{"payload.initial_angle": 0.05, "payload.rope_damping": 0.0, "simulation.dt": 0.005}
    )
    pendulum = cranedyn.simulate(base.replace({"simulation.model": "pendulum"}))
    diffs = []
    for k in (1e7, 1e8):
        elastic = cranedyn.simulate(base.replace({"payload.rope_stiffness": k}))
        diffs.append(np.abs(elastic.swing_angle - pendulum.swing_angle).max())
    # The difference comes from the static stretch m_p g / k (the pendulum is longer by it):
    # it falls like 1 / k, and is 0.1 % of the swing at k = 1e8 N/m (stretch 0.6 mm on 4 m).
    assert 8.0 < diffs[0] / diffs[1] < 12.0
    assert diffs[1] < 2e-3 * 0.05


def moving_oscillator_reference(girder, m_u, m_s, k, c, g, speed, t_end, t_eval):
    """The classical moving sprung-mass problem in its textbook form (e.g. Yang, Yau & Wu,
    Vehicle–Bridge Interaction Dynamics, 2004, ch. 2), integrated with solve_ivp.

    Unsprung mass m_u rides the beam at constant speed; the sprung mass m_s has the absolute
    vertical displacement y (downward) and hangs on a spring k and dashpot c:

        m_s ÿ + c (ẏ − Ẇ) + k (y − W) = m_s g
        m_b (q̈_i + 2ζω_i q̇_i + ω_i² q_i) = φ_i [m_u (g − Ẅ) + k (y − W) + c (ẏ − Ẇ)]

    with W = Σ φ_i q_i under the mass and Ẅ = φᵀq̈ + 2v φ'ᵀq̇ + v² φ''ᵀq. Returns the spring
    force k (y − W) + c (ẏ − Ẇ) and the midspan deflection at ``t_eval``.
    """
    n, m_b, om, z = girder.modes, girder.modal_mass, girder.omega, girder.damping_ratios
    kw = girder.wavenumbers

    def parts(t, state):
        q, qd, y, yd = state[:n], state[n : 2 * n], state[2 * n], state[2 * n + 1]
        x = speed * t
        phi, dphi, ddphi = np.sin(kw * x), kw * np.cos(kw * x), -(kw**2) * np.sin(kw * x)
        w, wd = phi @ q, phi @ qd + speed * dphi @ q
        spring = k * (y - w) + c * (yd - wd)
        return q, qd, yd, phi, dphi, ddphi, spring

    def rhs(t, state):
        q, qd, yd, phi, dphi, ddphi, spring = parts(t, state)
        h = 2 * speed * dphi @ qd + speed**2 * ddphi @ q
        # m_b q̈ + m_u φ (φᵀq̈) = φ [m_u (g − h) + spring] − m_b (2ζω q̇ + ω² q)
        mass = m_b * np.eye(n) + m_u * np.outer(phi, phi)
        force = phi * (m_u * (g - h) + spring) - m_b * (2 * z * om * qd + om**2 * q)
        qdd = np.linalg.solve(mass, force)
        ydd = g - spring / m_s
        return np.concatenate([qd, qdd, [yd, ydd]])

    y0 = np.concatenate([np.zeros(2 * n), [m_s * g / k, 0.0]])  # spring at its static stretch
    sol = solve_ivp(rhs, (0, t_end), y0, t_eval=t_eval, method="DOP853", rtol=1e-9, atol=1e-12)
    spring = np.array([parts(t, s)[-1] for t, s in zip(sol.t, sol.y.T, strict=True)])
    midspan = girder.deflection(sol.y[:n].T, girder.length / 2)
    return spring, midspan


def test_without_swing_it_is_the_moving_oscillator():
    speed = 6.0
    scenario = cranedyn.load_scenario(
        {
            **_small_scenario().to_dict(),
            "motion": {
                "profile": "uniform",
                "start": 0.0,
                "max_speed": speed,
                "distance": PARAMS["L"],
            },  # fmt: skip
        }
    ).replace({"simulation.dt": 0.001, "simulation.duration": PARAMS["L"] / speed})
    girder = build_model(scenario).girder
    errors = []
    for dt in (0.001, 0.0005):
        result = cranedyn.simulate(scenario.replace({"simulation.dt": dt}))
        spring, midspan = moving_oscillator_reference(
            girder, PARAMS["m_c"], PARAMS["m_p"], PARAMS["k"], PARAMS["c"], PARAMS["g"], speed,
            PARAMS["L"] / speed, result.time,
        )  # fmt: skip
        assert np.abs(result.swing_angle).max() == 0.0  # nothing excites the swing
        tension_err = np.max(np.abs(result.rope_tension - spring) / np.abs(spring))
        scale = np.abs(midspan).max()
        errors.append((tension_err, np.abs(result.midspan_deflection - midspan).max() / scale))
    (te1, we1), (te2, we2) = errors
    # Second order (Hughes, §9.1): the errors fall about fourfold when dt is halved, which a
    # difference in the equations would not do; the bounds at dt = 1 ms are 2.5 times the
    # measured 4e-5 (tension) and 9e-5 (deflection).
    assert 3.0 < te1 / te2 < 5.0 and 3.0 < we1 / we2 < 5.0
    assert te1 < 1e-4 and we1 < 2.2e-4
    # The sprung mass really oscillates: the spring force departs from m_p g.
    assert np.ptp(spring) > 0.01 * PARAMS["m_p"] * PARAMS["g"]


def test_elastic_pendulum_needs_a_rope_stiffness():
    data = _small_scenario().to_dict()
    del data["payload"]["rope_stiffness"]
    with pytest.raises(cranedyn.ScenarioError, match="payload.rope_EA"):
        cranedyn.load_scenario(data)
    data["payload"]["rope_EA"] = 1e8
    model = build_model(cranedyn.load_scenario(data))
    assert model.k == pytest.approx(1e8 / PARAMS["l"])
    data["payload"]["rope_stiffness"] = 1e6
    with pytest.raises(cranedyn.ScenarioError, match="not both"):
        cranedyn.load_scenario(data)


def test_compiled_kernel_matches_reference():
    scenario = _small_scenario(
        **{"payload.initial_angle": 0.05, "simulation.dt": 0.01, "simulation.duration": 4.0}
    )
    reference_run = cranedyn.simulate(scenario)
    kernel_run = cranedyn.simulate(scenario.replace({"simulation.integrator": "kernel"}))
    for name in ("swing_angle", "rope_tension", "wheel_load", "midspan_deflection"):
        a, b = kernel_run[name], reference_run[name]
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max(), name
    np.testing.assert_allclose(
        kernel_run.modal_coordinates, reference_run.modal_coordinates, rtol=0, atol=1e-10 *
        np.abs(reference_run.modal_coordinates).max(),
    )  # fmt: skip
