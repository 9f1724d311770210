"""The spherical payload block's equations, derived here with sympy from the energies.

The payload hangs on a rigid rope of prescribed length l(t) (the hoist) from a trolley at
``(x_c(t), Y(t), −W(t))`` (the public convention of docs/model.md: x along the girder, y along
the runway, z up) at ``r = r_c + l (sinθx cosθy, sinθy, −cosθx cosθy)``. Lagrange's equations
for θx and θy, the rope tension from Newton's law on the payload, the wheel load and the
lateral wheel force from Newton's law on the trolley are compared at random states with
:class:`SphericalPendulumBlock`'s ``residual``, ``load`` and ``outputs`` and with
:func:`~cranedyn.model.lateral.lateral_wheel_force`; the hoist's terms (those in l̇ and l̈)
also on their own; the ``partials`` with central differences of them. The states are random
(not on a motion), so each quantity is compared in the form the block uses.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

from cranedyn.model.drive import LoadPoint, drive_row
from cranedyn.model.lateral import lateral_wheel_force
from cranedyn.model.payloads import SphericalPendulumBlock

M_C, M_P, L, G = 3.0e3, 1.2e4, 7.5, 9.81


@functools.cache
def _derived():
    t = sp.Symbol("t", real=True)
    mc, mp, g = sp.symbols("m_c m_p g", positive=True)
    thx, thy = sp.Function("thx")(t), sp.Function("thy")(t)
    xc, Y, W = sp.Function("xc")(t), sp.Function("Y")(t), sp.Function("W")(t)
    l = sp.Function("ell")(t)  # the hoist's rope length, prescribed
    r_c = sp.Matrix([xc, Y, -W])
    r_p = r_c + l * sp.Matrix([sp.sin(thx) * sp.cos(thy), sp.sin(thy), -sp.cos(thx) * sp.cos(thy)])
    v_p = r_p.diff(t)
    lag = mp / 2 * v_p.dot(v_p) - mp * g * r_p[2]
    rows = [sp.diff(sp.diff(lag, sp.diff(c, t)), t) - sp.diff(lag, c) for c in (thx, thy)]
    acc_p = r_p.diff(t, 2)
    tension = mp * (acc_p + sp.Matrix([0, 0, g])).dot(r_c - r_p) / l
    # the trolley's vertical balance: the girder carries m_c (g − Ẅ) and the rope's pull
    # down, which is the force holding the payload up, m_p (z̈_p + g): the forms agree on a
    # motion, and the block's is this one at any state
    wheel = mc * (g + r_c.diff(t, 2)[2]) + mp * (acc_p[2] + g)
    # the trolley's balance across the girder: the rope pulls it by −m_p ÿ_p, the girder
    # accelerates it by Ÿ, so it pushes the girder (+y) with −m_c Ÿ − m_p ÿ_p
    lateral = -mc * r_c.diff(t, 2)[1] - mp * acc_p[1]

    sym = sp.symbols("tx ty dx dy ax ay a b wdd l ld ldd")
    tx, ty, dx, dy, ax, ay, a, b, wdd, ll, ld, ldd = sym
    subs = [
        (sp.diff(thx, t, 2), ax), (sp.diff(thy, t, 2), ay),
        (sp.diff(thx, t), dx), (sp.diff(thy, t), dy), (thx, tx), (thy, ty),
        (sp.diff(xc, t, 2), a), (sp.diff(Y, t, 2), b), (sp.diff(W, t, 2), wdd),
        (sp.diff(l, t, 2), ldd), (sp.diff(l, t), ld), (l, ll),
    ]  # fmt: skip

    def plain(expr):
        for old, new in subs:
            expr = expr.subs(old, new)
        return sp.simplify(expr)

    args = (mc, mp, g, *sym)
    expressions = (*rows, tension, wheel, lateral)
    return tuple(sp.lambdify(args, plain(e), "numpy") for e in expressions)


def _point(a, b, hoist=(0.0, 0.0, 0.0, 0.0)):
    """A load point with the trolley's a, the bridge's b and the hoist's (l − l(0), l̇, l̈,
    released mass)."""
    dl, ld, ldd, released = hoist
    row = drive_row(3.0, 0.4, a, ydd=b, dl=dl, ld=ld, ldd=ldd, released=released)
    return LoadPoint(np.zeros(2), np.zeros(2), np.zeros(2), row)


def _random_hoist(rng):
    """(l − l(0) (m), l̇ (m/s), l̈ (m/s²), released mass (kg)) at random."""
    return rng.uniform(-3.0, 3.0), rng.normal(), rng.normal(), rng.uniform(0.0, 0.5 * M_P)


@pytest.mark.parametrize("hoisting", [False, True])
def test_block_rows_load_and_tension_are_lagranges(hoisting):
    row_x, row_y, tension, wheel, lateral = _derived()
    block = SphericalPendulumBlock(M_C, M_P, L, G)
    rng = np.random.default_rng(12)
    for _ in range(20):
        y, yd, ydd = rng.uniform(-1.2, 1.2, 2), rng.normal(size=2), rng.normal(size=2)
        a, b, w_dd = rng.normal(size=3)
        hoist = _random_hoist(rng) if hoisting else (0.0, 0.0, 0.0, 0.0)
        dl, ld, ldd, released = hoist
        mp, length = M_P - released, L + dl
        args = (M_C, mp, G, *y, *yd, *ydd, a, b, w_dd, length, ld, ldd)
        p = _point(a, b, hoist)
        got = block.residual(w_dd, y, yd, ydd, p)
        # the block's rows are Lagrange's as they stand (m_p l² cos²θy θ̈x + ...)
        want = np.array([row_x(*args), row_y(*args)])
        scale = M_P * L * (L + G + 1)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 * scale)
        assert block.load(w_dd, y, yd, ydd, p) == pytest.approx(wheel(*args), rel=1e-12)
        out = block.outputs(np.array([w_dd]), y[None], yd[None], ydd[None], p)
        assert out["rope_tension"][0] == pytest.approx(tension(*args), rel=1e-11, abs=1e-6)
        assert out["wheel_load"][0] == pytest.approx(wheel(*args), rel=1e-12)
        assert out["payload_depth"][0] == pytest.approx(length * np.cos(y[0]) * np.cos(y[1]))
        h = lateral_wheel_force(block, y, yd, ydd, p)
        assert h == pytest.approx(lateral(*args), rel=1e-11, abs=1e-9 * M_P)
        if not hoisting:
            continue
        # the hoist's terms on their own: what l̇ and l̈ add at the same l, against Lagrange's
        still = (dl, 0.0, 0.0, released)
        base = (M_C, mp, G, *y, *yd, *ydd, a, b, w_dd, length, 0.0, 0.0)
        p0 = _point(a, b, still)
        added = got - block.residual(w_dd, y, yd, ydd, p0)
        want_added = want - np.array([row_x(*base), row_y(*base)])
        np.testing.assert_allclose(added, want_added, rtol=0, atol=1e-11 * scale)
        assert abs(want_added).max() > 1e-3 * scale  # the terms are there to compare
        for got_f, want_f in (
            (block.load(w_dd, y, yd, ydd, p) - block.load(w_dd, y, yd, ydd, p0),
             wheel(*args) - wheel(*base)),
            (h - lateral_wheel_force(block, y, yd, ydd, p0), lateral(*args) - lateral(*base)),
        ):  # fmt: skip
            assert got_f == pytest.approx(want_f, rel=1e-9, abs=1e-9 * M_P * G)


@pytest.mark.parametrize("hoisting", [False, True])
def test_partials_are_the_derivatives_of_the_rows_and_the_load(hoisting):
    """Central differences with h = 1e-6: truncation O(h²) ~ 1e-12 relative, round-off
    ~ 1e-16 / h = 1e-10 relative; the bound 1e-7 of each quantity's scale covers both."""
    block = SphericalPendulumBlock(M_C, M_P, L, G)
    rng = np.random.default_rng(5)
    h = 1e-6
    for _ in range(10):
        state = [rng.uniform(-1.0, 1.0, 2), rng.normal(size=2), rng.normal(size=2)]
        a, b, w_dd = rng.normal(size=3)
        p = _point(a, b, _random_hoist(rng) if hoisting else (0.0, 0.0, 0.0, 0.0))
        d = block.partials(w_dd, *state, p)

        def at(which, j, step, state=state, w_dd=w_dd, p=p):
            moved = [s.copy() for s in state]
            moved[which][j] += step
            return (
                block.load(w_dd, *moved, p),
                block.residual(w_dd, *moved, p),
            )

        # partials are ordered (∂/∂ÿ, ∂/∂ẏ, ∂/∂y); the state is (y, ẏ, ÿ)
        for k, which in enumerate((2, 1, 0)):
            for j in range(2):
                (lp, rp), (lm, rm) = at(which, j, h), at(which, j, -h)
                scale = M_P * L * (L + G + 1)
                assert d.load_y[k][j] == pytest.approx((lp - lm) / (2 * h), abs=1e-7 * scale)
                np.testing.assert_allclose(
                    d.res_y[k][:, j], (rp - rm) / (2 * h), rtol=0, atol=1e-7 * scale
                )
        lp, lm = block.load(w_dd + h, *state, p), block.load(w_dd - h, *state, p)
        assert d.load_w == pytest.approx((lp - lm) / (2 * h), rel=1e-7)
        rp, rm = block.residual(w_dd + h, *state, p), block.residual(w_dd - h, *state, p)
        np.testing.assert_allclose(d.res_w, (rp - rm) / (2 * h), rtol=0, atol=1e-7 * scale)
