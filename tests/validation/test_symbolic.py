"""The implemented equations of motion against a symbolic Lagrange derivation (sympy).

Source of the reference: the energies of docs/model.md, written here in sympy for N = 2 sine
modes with the trolley on a prescribed path x_c(t),

    T = ½∫ρA ẇ² dx + ½m_c(v² + Ẇ²) + ½m_p[(d/dt(x_c + l sinθ))² + (d/dt(W + l cosθ))²]
    V = ½∫EI w''² dx − m_c g W − m_p g (W + l cosθ),     W = w(x_c(t), t),

with the beam integrals done by sympy and the modal damping added as the generalised force
−2ζω_i m_b q̇_i. The Euler–Lagrange expressions d/dt ∂L/∂ċ − ∂L/∂c − Q are compared with
``models.*.residual`` at random states, to round-off; their symbolic derivatives with the
three Jacobians. Nothing here calls the code to build the expected values.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

from cranedyn.model.crane import ElasticPendulum, MovingForce, MovingMass, Pendulum
from cranedyn.model.girder import ModalGirder

N = 2
# A small crane with unequal magnitudes, so that a misplaced factor cannot hide.
PARAMS = {
    "L": 7.0,
    "E": 2.1e11,
    "rho": 7850.0,
    "A": 0.012,
    "I": 3.0e-4,
    "zeta": 0.03,
    "m_c": 900.0,
    "m_p": 2500.0,
    "l": 4.0,
    "g": 9.81,
}


def _girder(modes: int = N) -> ModalGirder:
    p = PARAMS
    return ModalGirder(p["L"], p["E"] * p["I"], p["rho"] * p["A"], modes, p["zeta"])


def _model(name: str, modes: int = N):
    p = PARAMS
    if name == "elastic_pendulum":
        return ElasticPendulum(
            _girder(modes), p["m_c"], p["m_p"], p["l"], p["g"], rope_stiffness=4e6, rope_damping=2e3
        )
    cls = {"force": MovingForce, "mass": MovingMass, "pendulum": Pendulum}[name]
    return cls(_girder(modes), p["m_c"], p["m_p"], p["l"], p["g"])


def _random_extra_dofs(rng, model, u, vel, acc):
    """Set the payload unknowns after the girder's: θ of order 1 rad, a rope stretch of mm."""
    if model.n_dof == model.N + 2:  # [q; s; θ]
        u[-2], vel[-2], acc[-2] = rng.uniform(0, 2e-3), rng.normal() * 1e-2, rng.normal() * 1e-1
    if model.n_dof > model.N:
        u[-1], vel[-1], acc[-1] = rng.uniform(-1, 1), rng.normal(), rng.normal()


T_, X_ = sp.symbols("t x", real=True)
L_, E_, RHO, A_, I_ = sp.symbols("L E rho A I", positive=True)
Q_ = [sp.Function(f"q{i}")(T_) for i in range(1, N + 1)]
W_ = sum(sp.sin(i * sp.pi * X_ / L_) * Q_[i - 1] for i in range(1, N + 1))


@functools.cache
def _beam_energies():
    """½∫ρA ẇ² dx and ½∫EI w''² dx over the span, integrated by sympy."""
    kinetic = RHO * A_ / 2 * sp.integrate(sp.diff(W_, T_) ** 2, (X_, 0, L_))
    strain = E_ * I_ / 2 * sp.integrate(sp.diff(W_, X_, 2) ** 2, (X_, 0, L_))
    return kinetic, strain


@functools.cache
def _lagrange(name: str):
    """Euler–Lagrange residuals and their Jacobians for one model, as numpy functions.

    Returns ``(residual, jacobians)``; both take ``(acc, u, vel, x, v, a)``.
    """
    t, x, q, w = T_, X_, Q_, W_
    L, E, rho, A, I = L_, E_, RHO, A_, I_
    zeta, m_c, m_p, l, g = sp.symbols("zeta m_c m_p l g", positive=True)
    xc = sp.Function("x_c")(t)
    th = sp.Function("theta")(t)
    beam_kinetic, beam_strain = _beam_energies()
    W = w.subs(x, xc)
    Wd = sp.diff(W, t)
    if name == "force":
        coords = q
        T = beam_kinetic
        V = beam_strain - (m_c + m_p) * g * W
    elif name == "mass":
        coords = q
        T = beam_kinetic + (m_c + m_p) / 2 * (sp.diff(xc, t) ** 2 + Wd**2)
        V = beam_strain - (m_c + m_p) * g * W
    else:
        coords = [*q, th]
        X = xc + l * sp.sin(th)
        Y = W + l * sp.cos(th)
        T = (
            beam_kinetic
            + m_c / 2 * (sp.diff(xc, t) ** 2 + Wd**2)
            + m_p / 2 * (sp.diff(X, t) ** 2 + sp.diff(Y, t) ** 2)
        )
        V = beam_strain - m_c * g * W - m_p * g * Y
    lag = T - V
    m_b = rho * A * L / 2
    omega = [(i * sp.pi / L) ** 2 * sp.sqrt(E * I / (rho * A)) for i in range(1, N + 1)]
    damping = [-2 * zeta * omega[i] * m_b * sp.diff(q[i], t) for i in range(N)] + [0] * (
        len(coords) - N
    )
    el = [
        sp.diff(sp.diff(lag, sp.diff(c, t)), t) - sp.diff(lag, c) - damping[k]
        for k, c in enumerate(coords)
    ]

    n = len(coords)
    acc = sp.symbols(f"acc0:{n}", real=True)
    pos = sp.symbols(f"u0:{n}", real=True)
    vel = sp.symbols(f"vel0:{n}", real=True)
    X0, v, a = sp.symbols("X0 v a", real=True)
    # Highest derivatives first, so that a lower one never eats part of a higher one.
    subs = [(sp.diff(c, t, 2), acc[k]) for k, c in enumerate(coords)]
    subs += [(sp.diff(xc, t, 2), a)]
    subs += [(sp.diff(c, t), vel[k]) for k, c in enumerate(coords)]
    subs += [(sp.diff(xc, t), v)]
    subs += [(c, pos[k]) for k, c in enumerate(coords)] + [(xc, X0)]
    values = {sp.Symbol(k, positive=True): val for k, val in PARAMS.items()}
    residual = [sp.expand(e.doit().subs(subs)).subs(values) for e in el]
    assert all(not r.has(t) for r in residual), "a time derivative was left unsubstituted"
    jac = [
        sp.Matrix(residual).jacobian(list(acc)),
        sp.Matrix(residual).jacobian(list(vel)),
        sp.Matrix(residual).jacobian(list(pos)),
    ]
    args = (acc, pos, vel, X0, v, a)
    f_res = sp.lambdify(args, residual, "numpy")
    f_jac = sp.lambdify(args, jac, "numpy")
    return (
        lambda *z: np.array(f_res(*z), float),
        lambda *z: [np.array(j, float) for j in f_jac(*z)],
    )


def _random_state(rng, n):
    """A random state of realistic size: q of a few mm, θ up to ±1 rad (large angles)."""
    scale_u = np.r_[1e-3 * np.ones(N), 1.0][:n]
    u = rng.uniform(-1, 1, n) * scale_u
    vel = rng.uniform(-1, 1, n) * scale_u * 5
    acc = rng.uniform(-1, 1, n) * scale_u * 50
    x = rng.uniform(0.05, 0.95) * PARAMS["L"]
    v, a = rng.uniform(-2, 2), rng.uniform(-1, 1)
    return acc, u, vel, x, v, a


def _scale(model, u, vel, acc) -> float:
    """Magnitude of the largest individual term of R: round-off is relative to it."""
    p = PARAMS
    m_b = model.m_b
    terms = [
        m_b * np.max(model.omega**2 * np.abs(u[:N])),
        m_b * np.max(np.abs(acc[:N])),
        (p["m_c"] + p["m_p"]) * p["g"],
        p["m_p"] * p["l"] ** 2 * np.max(np.abs(acc)),
    ]
    return float(max(terms))


MODELS = ["force", "mass", "pendulum"]


@pytest.mark.parametrize("name", MODELS)
def test_residual_matches_lagrange_equations(name):
    residual, _ = _lagrange(name)
    model = _model(name)
    rng = np.random.default_rng(20261213)
    for _ in range(20):
        acc, u, vel, x, v, a = _random_state(rng, model.n_dof)
        expected = residual(acc, u, vel, x, v, a)
        got = model.residual(acc, u, vel, model.load_point(x, v, a, True))
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * _scale(model, u, vel, acc))


@pytest.mark.parametrize("name", MODELS)
def test_jacobians_match_symbolic_derivatives(name):
    _, jacobians = _lagrange(name)
    model = _model(name)
    rng = np.random.default_rng(7)
    labels = ("dR/d(acc)", "dR/d(vel)", "dR/du")
    for _ in range(10):
        acc, u, vel, x, v, a = _random_state(rng, model.n_dof)
        expected = jacobians(acc, u, vel, x, v, a)
        got = model.jacobians(acc, u, vel, model.load_point(x, v, a, True))
        for label, g_, e_ in zip(labels, got, expected, strict=True):
            scale = np.max(np.abs(e_))
            np.testing.assert_allclose(g_, e_, rtol=0, atol=1e-12 * scale, err_msg=label)


ALL_MODELS = [*MODELS, "elastic_pendulum"]


@pytest.mark.parametrize("name", ALL_MODELS)
def test_mass_matrix_is_symmetric(name):
    model = _model(name, modes=6)
    rng = np.random.default_rng(3)
    for _ in range(5):
        n = model.n_dof
        u, vel, acc = rng.normal(size=n) * 1e-3, rng.normal(size=n), rng.normal(size=n)
        _random_extra_dofs(rng, model, u, vel, acc)
        point = model.load_point(rng.uniform(0, PARAMS["L"]), 0.7, -0.3, True)
        m_acc, _, _ = model.jacobians(acc, u, vel, point)
        np.testing.assert_allclose(m_acc, m_acc.T, rtol=0, atol=1e-14 * np.max(np.abs(m_acc)))
        # and positive definite: the kinetic energy is a positive quadratic form
        assert np.all(np.linalg.eigvalsh(m_acc) > 0)


@pytest.mark.parametrize("name", ALL_MODELS)
def test_jacobians_match_finite_differences(name):
    """Central differences of ``residual`` for N = 6 (beyond the symbolic N = 2), every model."""
    model = _model(name, modes=6)
    rng = np.random.default_rng(11)
    n = model.n_dof
    for _ in range(5):
        u = rng.normal(size=n) * 1e-3
        vel = rng.normal(size=n) * 1e-2
        acc = rng.normal(size=n) * 1e-1
        _random_extra_dofs(rng, model, u, vel, acc)
        point = model.load_point(rng.uniform(0, PARAMS["L"]), 1.3, 0.4, True)
        got = model.jacobians(acc, u, vel, point)
        args = [acc, u, vel]
        # jacobians() returns (∂R/∂ü, ∂R/∂u̇, ∂R/∂u); residual() takes (ü, u, u̇)
        for which, arg in ((0, 0), (1, 2), (2, 1)):
            fd = np.empty((n, n))
            for j in range(n):
                # R is affine in ü and u̇ and smooth in u: a large step keeps round-off small
                h = 1e-4 * np.max(np.abs(args[arg]))
                plus = [z.copy() for z in args]
                minus = [z.copy() for z in args]
                plus[arg][j] += h
                minus[arg][j] -= h
                fd[:, j] = (model.residual(*plus, point) - model.residual(*minus, point)) / (2 * h)
            scale = np.max(np.abs(got[which]))
            np.testing.assert_allclose(got[which], fd, rtol=0, atol=1e-6 * scale)


def test_pendulum_outputs_match_newton_on_the_payload():
    """Rope tension and wheel load from Newton's second law on payload and trolley.

    Independent route: with the payload at (x_c + l sinθ, W + l cosθ) (downward positive) and
    the cable pulling it toward the trolley along (−sinθ, −cosθ),
    ``T_r = m_p (g cosθ − Ẍ sinθ − Ÿ cosθ)``; the trolley's vertical balance then gives the
    wheel load ``P = m_c (g − Ẅ) + T_r cosθ``.
    """
    t = sp.symbols("t", real=True)
    L, l = PARAMS["L"], PARAMS["l"]
    xc = sp.Function("x_c")(t)
    q = [sp.Function(f"q{i}")(t) for i in range(1, N + 1)]
    th = sp.Function("theta")(t)
    W = sum(sp.sin(i * sp.pi * xc / L) * q[i - 1] for i in range(1, N + 1))
    X, Y = xc + l * sp.sin(th), W + l * sp.cos(th)
    mp, mc, g = PARAMS["m_p"], PARAMS["m_c"], PARAMS["g"]
    tension = mp * (g * sp.cos(th) - sp.diff(X, t, 2) * sp.sin(th) - sp.diff(Y, t, 2) * sp.cos(th))
    wheel = mc * (g - sp.diff(W, t, 2)) + tension * sp.cos(th)
    coords = [*q, th]
    n = len(coords)
    acc, pos, vel = (sp.symbols(f"{s}0:{n}", real=True) for s in ("acc", "u", "vel"))
    X0, v, a = sp.symbols("X0 v a", real=True)
    subs = [(sp.diff(c, t, 2), acc[k]) for k, c in enumerate(coords)] + [(sp.diff(xc, t, 2), a)]
    subs += [(sp.diff(c, t), vel[k]) for k, c in enumerate(coords)] + [(sp.diff(xc, t), v)]
    subs += [(c, pos[k]) for k, c in enumerate(coords)] + [(xc, X0)]
    on_shell = -(sp.diff(xc, t, 2) * sp.cos(th) + (g - sp.diff(W, t, 2)) * sp.sin(th)) / l
    exprs = [tension.subs(subs), wheel.subs(subs), on_shell.subs(subs)]
    f = sp.lambdify((acc, pos, vel, X0, v, a), exprs, "numpy")

    model = _model("pendulum")
    rng = np.random.default_rng(5)
    states = []
    for _ in range(8):
        acc_k, *rest = _random_state(rng, n)
        acc_k[-1] = f(acc_k, *rest)[2]  # θ̈ does not enter Ẅ, so this is exact
        states.append((acc_k, *rest))
    acc_b, u_b, vel_b = (np.array([s[k] for s in states]) for k in range(3))
    x_b, v_b, a_b = (np.array([s[k] for s in states]) for k in range(3, 6))
    out = model.outputs(acc_b, u_b, vel_b, model.load_points(x_b, v_b, a_b, np.ones(8, bool)))
    for k, s in enumerate(states):
        expected_tension, expected_wheel, _ = f(*s)
        scale = (mc + mp) * g
        assert out["rope_tension"][k] == pytest.approx(expected_tension, abs=1e-12 * scale)
        assert out["wheel_load"][k] == pytest.approx(expected_wheel, abs=1e-12 * scale)


def test_trolley_off_the_span_loads_nothing():
    """Outside [0, L] the mode shapes are zero (docs/model.md): free girder, rigid-support
    pendulum ``l θ̈ + a cosθ + g sinθ = 0``."""
    model = _model("pendulum", modes=4)
    p = PARAMS
    rng = np.random.default_rng(2)
    n = model.n_dof
    acc, u, vel = rng.normal(size=n), rng.normal(size=n) * 1e-3, rng.normal(size=n) * 1e-2
    u[-1] = 0.4
    a = 0.3
    r = model.residual(acc, u, vel, model.load_point(p["L"] + 1.0, 1.0, a, None))
    m_b = p["rho"] * p["A"] * p["L"] / 2
    omega = (np.arange(1, 5) * np.pi / p["L"]) ** 2 * np.sqrt(p["E"] * p["I"] / (p["rho"] * p["A"]))
    free = m_b * (acc[:4] + 2 * p["zeta"] * omega * vel[:4] + omega**2 * u[:4])
    np.testing.assert_allclose(r[:4], free, rtol=1e-13)
    th = u[-1]
    swing = p["m_p"] * p["l"] * (p["l"] * acc[-1] + a * np.cos(th) + p["g"] * np.sin(th))
    assert r[-1] == pytest.approx(swing, rel=1e-13)
