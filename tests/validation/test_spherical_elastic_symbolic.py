"""The spherical elastic rope block's equations, derived here with sympy from the energies.

The payload hangs from a trolley at ``r_c = (x_c(t), Y(t), −W(t))`` (x along the girder, y
along the runway, z up) on an elastic rope of unstretched length l(t) and stretch s, at
``r = r_c + (l + s)(sinθx cosθy, sinθy, −cosθx cosθy)``: the public convention of
docs/model.md with the stretched length. With the rope's energy ½ k s² and dissipation ½ c ṡ²,
Lagrange's equations for s, θx and θy, the rope force from Newton's law on the payload, the
wheel load and the lateral wheel force from Newton's law on the trolley are compared at random
states with :class:`SphericalElasticRopeBlock`'s ``residual``, ``load``, ``outputs`` and
``lateral_force``; its ``partials`` and ``lateral_partials`` with central differences of them.
The states are random (not on a motion), so each quantity is compared in the form the block
uses (the forms agree on a motion).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

from cranedyn.model.drive import LoadPoint, drive_row
from cranedyn.model.payloads import SphericalElasticRopeBlock

M_C, M_P, L0, G, K, C = 3.0e3, 1.2e4, 7.5, 9.81, 2.0e6, 5.0e3


@functools.cache
def _derived():
    t = sp.Symbol("t", real=True)
    mc, mp, g, k, c = sp.symbols("m_c m_p g k c", positive=True)
    s, thx, thy = (sp.Function(name)(t) for name in ("s", "thx", "thy"))
    xc, Y, W, ell = (sp.Function(name)(t) for name in ("xc", "Y", "W", "ell"))
    r_c = sp.Matrix([xc, Y, -W])
    rho = ell + s
    unit = sp.Matrix([sp.sin(thx) * sp.cos(thy), sp.sin(thy), -sp.cos(thx) * sp.cos(thy)])
    r_p = r_c + rho * unit
    v_p = r_p.diff(t)
    lag = mp / 2 * v_p.dot(v_p) - mp * g * r_p[2] - k * s**2 / 2
    dissipation = c * s.diff(t) ** 2 / 2
    rows = [
        sp.diff(sp.diff(lag, sp.diff(q, t)), t) - sp.diff(lag, q) + sp.diff(dissipation, q.diff(t))
        for q in (s, thx, thy)
    ]
    acc_p, acc_c = r_p.diff(t, 2), r_c.diff(t, 2)
    tension = mp * (acc_p + sp.Matrix([0, 0, g])).dot(r_c - r_p) / rho
    # the trolley's vertical balance: m_c (g − Ẅ) and the pull holding the payload up,
    # m_p (z̈_p + g); across: the girder pushes the trolley and, through the rope, the payload
    wheel = mc * (g + acc_c[2]) + mp * (acc_p[2] + g)
    lateral = -mc * acc_c[1] - mp * acc_p[1]

    sym = sp.symbols("st tx ty sd dx dy sdd ax ay a b wdd l ld ldd")
    st, tx, ty, sd, dx, dy, sdd, ax, ay, a, b, wdd, l, ld, ldd = sym
    subs = [
        (sp.diff(s, t, 2), sdd), (sp.diff(thx, t, 2), ax), (sp.diff(thy, t, 2), ay),
        (sp.diff(s, t), sd), (sp.diff(thx, t), dx), (sp.diff(thy, t), dy),
        (s, st), (thx, tx), (thy, ty),
        (sp.diff(xc, t, 2), a), (sp.diff(Y, t, 2), b), (sp.diff(W, t, 2), wdd),
        (sp.diff(ell, t, 2), ldd), (sp.diff(ell, t), ld), (ell, l),
    ]  # fmt: skip

    def plain(expr):
        for old, new in subs:
            expr = expr.subs(old, new)
        return sp.expand(expr)

    args = (mc, mp, g, k, c, *sym)
    exprs = (*rows, tension, wheel, lateral)
    return tuple(sp.lambdify(args, plain(e), "numpy") for e in exprs)


def _point(rng, grounded=0.0):
    """A random drive row: trolley acceleration a, bridge acceleration b, hoist l(t) − l(0),
    l̇, l̈ (the released mass 0), and the contact state."""
    a, b, dl, ld, ldd = rng.normal(size=5)
    row = drive_row(3.0, 0.4, a, ydd=b, dl=dl, ld=ld, ldd=ldd, grounded=grounded)
    return LoadPoint(np.zeros(2), np.zeros(2), np.zeros(2), row), (a, b, L0 + dl, ld, ldd)


def _block():
    return SphericalElasticRopeBlock(M_C, M_P, L0, G, rope_stiffness=K, rope_damping=C)


def _state(rng):
    y = np.array([rng.normal(scale=0.05), *rng.uniform(-1.2, 1.2, 2)])
    return y, rng.normal(size=3), rng.normal(size=3)


def test_block_rows_loads_and_tension_are_lagranges():
    row_s, row_x, row_y, tension, wheel, lateral = _derived()
    block = _block()
    rng = np.random.default_rng(21)
    for _ in range(20):
        y, yd, ydd = _state(rng)
        p, (a, b, l, ld, ldd) = _point(rng)
        w_dd = rng.normal()
        args = (M_C, M_P, G, K, C, *y, *yd, *ydd, a, b, w_dd, l, ld, ldd)
        want = np.array([row_s(*args), row_x(*args), row_y(*args)])
        # Lagrange's rows as they stand (m_p ρ² cos²θy θ̈x + ...): round-off of terms of
        # size m_p ρ (ρ + g + 1) and k s
        scale = M_P * (L0 + 4) * (L0 + 4 + G + 1) + K * 0.2
        np.testing.assert_allclose(block.residual(w_dd, y, yd, ydd, p), want, atol=1e-12 * scale)
        assert block.load(w_dd, y, yd, ydd, p) == pytest.approx(wheel(*args), rel=1e-11)
        out = block.outputs(np.array([w_dd]), y[None], yd[None], ydd[None], p)
        assert out["wheel_load"][0] == pytest.approx(wheel(*args), rel=1e-11)
        assert float(block.lateral_force(y, yd, ydd, p)) == pytest.approx(
            lateral(*args), rel=1e-11, abs=1e-11 * scale
        )
        # the rope force of the block is k s + c ṡ; Newton's law on the payload gives the
        # same where the stretch row holds, i.e. T_newton = k s + c ṡ − r_s
        assert out["rope_tension"][0] - want[0] == pytest.approx(
            tension(*args), rel=1e-10, abs=1e-11 * scale
        )


def _central(block, state, p, w_dd, h):
    """Central differences of (P, r, H) along every unknown of ÿ, ẏ, y, and along Ẅ and b."""

    def at(which, j, step):
        moved = [v.copy() for v in state]
        moved[which][j] += step
        return (
            block.load(w_dd, *moved, p),
            block.residual(w_dd, *moved, p),
            float(block.lateral_force(*moved, p)),
        )

    def column(which, j):
        ahead, behind = at(which, j, h), at(which, j, -h)
        return tuple((x - y) / (2 * h) for x, y in zip(ahead, behind, strict=True))

    # partials are ordered (∂/∂ÿ, ∂/∂ẏ, ∂/∂y)
    return [[column(which, j) for j in range(3)] for which in (2, 1, 0)]


@pytest.mark.parametrize("grounded", [0.0, 1.0])
def test_partials_are_the_derivatives_of_the_rows_and_the_loads(grounded):
    """Central differences with h = 1e-6: truncation O(h²) ~ 1e-12 relative, round-off
    ~ 1e-16 / h = 1e-10 relative; the bound 1e-7 of each quantity's scale covers both."""
    block = _block()
    rng = np.random.default_rng(8)
    h = 1e-6
    scale = M_P * (L0 + 4) * (L0 + 4 + G + 1) + K
    for _ in range(10):
        state = list(_state(rng))
        p, _ = _point(rng, grounded)
        w_dd = rng.normal()
        d = block.partials(w_dd, *state, p)
        h_b, h_y, res_b = block.lateral_partials(*state, p)
        for n, cols in enumerate(_central(block, state, p, w_dd, h)):
            for j, (dload, dres, dlat) in enumerate(cols):
                assert d.load_y[n][j] == pytest.approx(dload, abs=1e-7 * scale)
                np.testing.assert_allclose(d.res_y[n][:, j], dres, rtol=0, atol=1e-7 * scale)
                assert h_y[n][j] == pytest.approx(dlat, abs=1e-7 * scale)
        lp, lm = block.load(w_dd + h, *state, p), block.load(w_dd - h, *state, p)
        assert d.load_w == pytest.approx((lp - lm) / (2 * h), rel=1e-7)
        rp, rm = block.residual(w_dd + h, *state, p), block.residual(w_dd - h, *state, p)
        np.testing.assert_allclose(d.res_w, (rp - rm) / (2 * h), rtol=0, atol=1e-7 * scale)
        # along the trolley's lateral acceleration b (the drive column Ÿ)
        moved = [LoadPoint(p.phi, p.dphi, p.ddphi, p.drive.copy()) for _ in range(2)]
        moved[0].drive[-1] += h
        moved[1].drive[-1] -= h
        dh = [float(block.lateral_force(*state, q)) for q in moved]
        dr = [block.residual(w_dd, *state, q) for q in moved]
        assert h_b == pytest.approx((dh[0] - dh[1]) / (2 * h), rel=1e-7)
        np.testing.assert_allclose(res_b, (dr[0] - dr[1]) / (2 * h), rtol=0, atol=1e-7 * scale)
