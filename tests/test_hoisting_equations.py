"""The hoisted payload blocks against Lagrange's equations with a rope length l(t), by sympy.

Lagrange's equations of the girder (N = 2 modes), the trolley on its prescribed path and the
payload on a rope whose unstretched length l(t) is prescribed (the hoist), derived here with
sympy and compared numerically with the residual of :mod:`cranedyn.model` at random states:

- rigid rope: the payload at ``(x_c + l sinθ, W + l cosθ)``, one unknown θ;
- elastic rope: at ``(x_c + (l + s) sinθ, W + (l + s) cosθ)`` storing ``½ k(t) s²`` with
  ``k(t) = n EA / l(t)`` and dissipating ``½ c ṡ²``.

Swing rows are the Lagrange equations for θ themselves (the blocks scale theirs by m_p l,
resp. m_p ρ, which is what Lagrange gives), so the rows compare one to one.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from cranedyn.model.crane import CraneModel
from cranedyn.model.drive import drive_row
from cranedyn.model.girder import ModalGirder
from cranedyn.model.payloads import ElasticRopeBlock, PendulumBlock

N_SYM = 2
GIRDER = ModalGirder(length=12.0, flexural_rigidity=4.0e8, mass_per_length=900.0, modes=N_SYM,
                     damping_ratio=0.02)  # fmt: skip
PARAMS = {"m_c": 2500.0, "m_p": 6000.0, "l0": 4.0, "g": 9.81, "EA": 1.2e7, "n": 4, "c": 4.0e3}


def _lagrange(elastic: bool):
    """R(acc, u, vel; x, v, a, l, l̇, l̈) of Lagrange's equations, as a numpy function."""
    t = sp.symbols("t")
    m_b, m_c, m_p, g, EA, c, zeta, L = sp.symbols("m_b m_c m_p g EA c zeta L", positive=True)
    om = sp.symbols(f"omega1:{N_SYM + 1}", positive=True)
    xc = sp.Function("x_c")(t)
    lt = sp.Function("l")(t)
    q = [sp.Function(f"q{i}")(t) for i in range(1, N_SYM + 1)]
    th = sp.Function("theta")(t)
    s = sp.Function("s")(t) if elastic else sp.Integer(0)
    phi = [sp.sin((i + 1) * sp.pi * xc / L) for i in range(N_SYM)]
    w = sum(p_ * q_ for p_, q_ in zip(phi, q, strict=True))
    rho = lt + s
    xp, zp = xc + rho * sp.sin(th), w + rho * sp.cos(th)
    kinetic = (
        sum(m_b * qi.diff(t) ** 2 for qi in q) / 2
        + m_c * (xc.diff(t) ** 2 + w.diff(t) ** 2) / 2
        + m_p * (xp.diff(t) ** 2 + zp.diff(t) ** 2) / 2
    )
    potential = (
        sum(m_b * o**2 * qi**2 for o, qi in zip(om, q, strict=True)) / 2
        - m_c * g * w
        - m_p * g * zp
    )
    dissipation = sum(m_b * zeta * o * qi.diff(t) ** 2 for o, qi in zip(om, q, strict=True))
    coords = [*q, s, th] if elastic else [*q, th]
    if elastic:
        potential += PARAMS["n"] * EA / lt * s**2 / 2  # k(t) = n EA / l(t): ∂V/∂s = k(t) s
        dissipation += c * s.diff(t) ** 2 / 2
    lag = kinetic - potential
    eqs = [lag.diff(u.diff(t)).diff(t) - lag.diff(u) + dissipation.diff(u.diff(t)) for u in coords]
    n = len(coords)
    uu, vv, aa = sp.symbols(f"u0:{n}"), sp.symbols(f"v0:{n}"), sp.symbols(f"a0:{n}")
    X, V, A, Lv, Ld, Ldd = sp.symbols("X V A Lv Ld Ldd")
    subs = {}
    for u, v_s, a_s in zip(coords, vv, aa, strict=True):
        subs[u.diff(t, 2)] = a_s
        subs[u.diff(t)] = v_s
    subs.update({xc.diff(t, 2): A, xc.diff(t): V, lt.diff(t, 2): Ldd, lt.diff(t): Ld})
    eqs = [e.subs(subs) for e in eqs]
    eqs = [
        e.subs({u: u_s for u, u_s in zip(coords, uu, strict=True)}).subs({xc: X, lt: Lv})
        for e in eqs
    ]
    values = {
        m_b: GIRDER.modal_mass, m_c: PARAMS["m_c"], m_p: PARAMS["m_p"], g: PARAMS["g"],
        EA: PARAMS["EA"], c: PARAMS["c"], zeta: GIRDER.damping_ratio, L: GIRDER.length,
    }  # fmt: skip
    values.update({o: val for o, val in zip(om, GIRDER.omega, strict=True)})
    fn = sp.lambdify([aa, uu, vv, X, V, A, Lv, Ld, Ldd], [e.subs(values) for e in eqs], "numpy")
    return lambda *args: np.array(fn(*args), dtype=float)


def _model(elastic: bool) -> CraneModel:
    p = PARAMS
    if elastic:
        block = ElasticRopeBlock(p["m_c"], p["m_p"], p["l0"], p["g"], rope_EA=p["n"] * p["EA"],
                                 rope_damping=p["c"])  # fmt: skip
    else:
        block = PendulumBlock(p["m_c"], p["m_p"], p["l0"], p["g"])
    return CraneModel(GIRDER, block)


@pytest.mark.parametrize("elastic", [False, True], ids=["pendulum", "elastic_pendulum"])
def test_hoisted_residual_matches_lagrange(elastic):
    lagrange = _lagrange(elastic)
    model = _model(elastic)
    rng = np.random.default_rng(11)
    n = model.n_dof
    for _ in range(6):
        acc, u, vel = (rng.normal(scale=0.3, size=n) for _ in range(3))
        if elastic:
            u[N_SYM] = abs(u[N_SYM]) * 0.05  # a taut rope: stretch > 0 (m)
        x, v, a = rng.uniform(0.5, 11.5), rng.normal(), rng.normal()
        l, ld, ldd = rng.uniform(2.0, 8.0), rng.normal(), rng.normal()
        row = drive_row(x, v, a, dl=l - PARAMS["l0"], ld=ld, ldd=ldd)
        point = model.point(row, True)
        expected = lagrange(acc, u, vel, x, v, a, l, ld, ldd)
        scale = np.abs(expected).max()
        # Both sides are the same polynomial in sin/cos evaluated in double precision: they
        # agree to round-off of the largest term (~1e-16 x a few hundred terms).
        np.testing.assert_allclose(model.residual(acc, u, vel, point), expected,
                                   rtol=1e-11, atol=1e-11 * scale)  # fmt: skip


@pytest.mark.parametrize("elastic", [False, True], ids=["pendulum", "elastic_pendulum"])
def test_hoisted_jacobians_match_finite_differences(elastic):
    model = _model(elastic)
    rng = np.random.default_rng(5)
    n = model.n_dof
    acc, u, vel = (rng.normal(scale=0.2, size=n) for _ in range(3))
    if elastic:
        u[N_SYM] = 0.02
    point = model.point(drive_row(5.0, 0.7, -0.4, dl=2.0, ld=-0.3, ldd=0.2), True)
    analytic = model.jacobians(acc, u, vel, point)
    h = 1e-6  # central differences: error ~ h² |R'''|, far below the 1e-6 tolerance
    # jacobians() gives (∂R/∂ü, ∂R/∂u̇, ∂R/∂u); residual() takes (ü, u, u̇)
    for which, jac in zip((0, 2, 1), analytic, strict=True):
        numeric = np.empty((n, n))
        for j in range(n):
            args_p = [acc.copy(), u.copy(), vel.copy()]
            args_m = [acc.copy(), u.copy(), vel.copy()]
            args_p[which][j] += h
            args_m[which][j] -= h
            numeric[:, j] = (model.residual(*args_p, point) - model.residual(*args_m, point)) / (
                2 * h
            )
        np.testing.assert_allclose(jac, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())
