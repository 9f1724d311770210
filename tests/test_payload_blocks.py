"""Each compiled payload block against its reference twin, and the kernel's border solve.

The reference blocks (:mod:`cranedyn.model.payloads`) give ``P``, ``r`` and the partial
derivatives separately; the compiled blocks (:mod:`cranedyn.solve.kernel`) give them combined
with the Newmark weights. At random states the two must agree to round-off: the tolerance
1e-12 relative to each quantity's scale is a few hundred ulps, the size of the cancellations
in the trigonometric terms. The border solve is checked against LAPACK on the same k × k
Schur complement for every block size the kernel allows.
"""

from __future__ import annotations

import numpy as np
import pytest

from cranedyn.model.crane import MODELS
from cranedyn.model.drive import DRIVE_COLUMNS, drive_row
from cranedyn.model.girder import ModalGirder
from cranedyn.solve import kernel

GIRDER = ModalGirder(31.0, 6.7e10, 6.0e3, 3, 0.02)
MASSES = (8.0e4, 3.0e5, 12.0, 9.81)
OPTIONS = {
    "elastic_pendulum": {"rope_stiffness": 4.0e7, "rope_damping": 3.0e3},
    "spherical_elastic_pendulum": {"rope_stiffness": 4.0e7, "rope_damping": 3.0e3},
}
#: the elastic rope whose stiffness follows the hoisted length, k = n EA / l(t)
EA_ROPE = {"rope_EA": 6 * 2.0e8, "rope_damping": 3.0e3}
#: contact states (grounded, slack) of the drive row: hanging, slack, grounded, both
CONTACTS = [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]


def _model(name, options=None):
    return MODELS[name](GIRDER, *MASSES, **(OPTIONS.get(name, {}) if options is None else options))


def _row(rng, hoist, contact=(0.0, 0.0)):
    """A random drive row with a random bridge acceleration (Ÿ, read by the spherical block,
    ignored by the others); with ``hoist`` also random rope-length change, rates, released
    mass and the contact state."""
    bridge = {"y": rng.normal(), "yd": rng.normal(), "ydd": rng.normal()}
    if not hoist:
        return drive_row(rng.uniform(0, 31), rng.normal(), rng.normal(), **bridge)
    grounded, slack = contact
    return drive_row(
        rng.uniform(0, 31), rng.normal(), rng.normal(), dl=rng.uniform(-3.0, 3.0),
        ld=rng.normal(), ldd=rng.normal(), released=rng.uniform(0.0, 2.0e5),
        grounded=grounded, slack=slack, **bridge,
    )  # fmt: skip


CASES = [(name, False, None, (0.0, 0.0)) for name in kernel.MODEL_IDS] + [
    (name, True, options, contact)
    for name, options in (("force", None), ("mass", None), ("pendulum", None),
                          ("elastic_pendulum", None), ("elastic_pendulum", EA_ROPE),
                          ("spherical_pendulum", None),
                          ("spherical_elastic_pendulum", None),
                          ("spherical_elastic_pendulum", EA_ROPE))
    for contact in (CONTACTS if "elastic" in name else [(0.0, 0.0)])
]  # fmt: skip


@pytest.mark.parametrize(("name", "hoist", "options", "contact"), CASES)
def test_compiled_block_matches_reference_block(name, hoist, options, contact):
    model = _model(name, options)
    block, n, k = model.block, model.N, model.block.size
    model_id, nb, _, par, *_ = kernel._parameters(model)
    assert nb == k
    rng = np.random.default_rng(9)
    for _ in range(5):
        u, v, acc = (rng.normal(scale=0.3, size=n + k) for _ in range(3))
        w_dd = rng.normal(scale=0.5)
        row = _row(rng, hoist, contact)
        p = model.point(row, True)
        gdt, bdt2 = rng.uniform(1e-3, 1e-2), rng.uniform(1e-6, 1e-4)
        y, yd, ydd = u[n:], v[n:], acc[n:]
        padded = [tuple(np.pad(w, (0, kernel.MAX_BLOCK - k))) for w in (y, yd, ydd)]
        load, alpha, r, e, f, d = kernel._terms(model_id, w_dd, tuple(row), *padded, gdt, bdt2, par)
        ref = block.partials(w_dd, y, yd, ydd, p)
        weights = (1.0, gdt, bdt2)
        scale = abs(block.load(w_dd, y, yd, ydd, p)) + 1.0
        assert load == pytest.approx(block.load(w_dd, y, yd, ydd, p), rel=1e-12)
        assert alpha == pytest.approx(-ref.load_w, rel=1e-12, abs=1e-12 * scale)
        r, e, f, d = np.array(r), np.array(e), np.array(f), np.array(d)
        # past the block's size everything is zero
        assert not r[k:].any() and not e[k:].any() and not f[k:].any()
        assert not d[k:].any() and not d[:, k:].any()
        out = kernel._outputs(model_id, w_dd, tuple(row), *padded, par)
        ref_out = block.outputs(np.array([w_dd]), y[None], yd[None], ydd[None], p)
        assert len(out) == len(kernel.BLOCK_OUTPUTS)
        for j, key in enumerate(kernel.BLOCK_OUTPUTS):
            assert out[j] == pytest.approx(ref_out[key][0], rel=1e-12, abs=1e-12), key
        # the events: the largest event function and which it is (inactive ones -inf)
        c_end, which = kernel._events(model_id, w_dd, tuple(row), *padded, par)
        functions = block.events(w_dd, y, yd, ydd, p)
        if functions.size == 0 or not np.isfinite(functions).any():
            assert (c_end, which) == (-np.inf, -1)
        else:
            assert which == int(np.argmax(functions))
            assert c_end == pytest.approx(functions.max(), rel=1e-12, abs=1e-12 * scale)
        if k == 0:
            continue
        e_ref = -sum(w * part for w, part in zip(weights, ref.load_y, strict=True))
        d_ref = sum(w * part for w, part in zip(weights, ref.res_y, strict=True))
        res = block.residual(w_dd, y, yd, ydd, p)
        for got, want in ((r[:k], res), (e[:k], e_ref), (f[:k], ref.res_w), (d[:k, :k], d_ref)):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("hoist", [False, True])
def test_compiled_lateral_force_matches_reference(hoist):
    """The lateral wheel force H and its partials (model.lateral) against the compiled
    ``_spherical_lateral_terms``, which combines them with the Newmark weights, at random
    states; with ``hoist`` the rope's l(t), l̇, l̈ and a released mass are random too. The
    reference partials against central differences of H (h = 1e-6: truncation ~1e-12,
    round-off ~1e-10 relative; bound 1e-7 of H's scale)."""
    from cranedyn.model.lateral import lateral_partials, lateral_wheel_force

    model = _model("spherical_pendulum")
    block = model.block
    model_id, _, _, par, *_ = kernel._parameters(model)
    rng = np.random.default_rng(21)
    h = 1e-6
    for _ in range(5):
        state = [rng.normal(scale=0.4, size=2) for _ in range(3)]
        row = _row(rng, hoist)
        p = model.point(row, True)
        gdt, bdt2 = rng.uniform(1e-3, 1e-2), rng.uniform(1e-6, 1e-4)
        padded = [tuple(np.pad(w, (0, kernel.MAX_BLOCK - 2))) for w in state]
        force, alpha_l, e_l, f_l = kernel._lateral_terms(model_id, tuple(row), *padded, gdt,
                                                         bdt2, par)  # fmt: skip
        h_b, h_y, res_b = lateral_partials(block, *state, p)
        want = lateral_wheel_force(block, *state, p)
        scale = abs(want) + block.m * 1.0
        assert force == pytest.approx(want, rel=1e-12, abs=1e-12 * scale)
        assert alpha_l == pytest.approx(-h_b, rel=1e-12)
        e_ref = -(h_y[0] + gdt * h_y[1] + bdt2 * h_y[2])
        np.testing.assert_allclose(np.array(e_l)[:2], e_ref, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(np.array(f_l)[:2], res_b, rtol=1e-12, atol=1e-12 * scale)
        # partials are ordered (∂/∂ÿ, ∂/∂ẏ, ∂/∂y); the state is (y, ẏ, ÿ)
        for k, which in enumerate((2, 1, 0)):
            for j in range(2):
                up, down = [s.copy() for s in state], [s.copy() for s in state]
                up[which][j] += h
                down[which][j] -= h
                diff = lateral_wheel_force(block, *up, p) - lateral_wheel_force(block, *down, p)
                assert h_y[k][j] == pytest.approx(diff / (2 * h), abs=1e-7 * scale)


def test_drive_tuple_has_every_column():
    rows = np.arange(2.0 * len(DRIVE_COLUMNS)).reshape(2, -1)
    assert kernel._drive(rows, 1) == tuple(rows[1])


@pytest.mark.parametrize("nb", range(kernel.MAX_BLOCK + 1))
def test_border_solve_matches_lapack(nb):
    rng = np.random.default_rng(nb)
    m = kernel.MAX_BLOCK
    for _ in range(10):
        r, e, f = (rng.normal(size=m) for _ in range(3))
        d = rng.normal(size=(m, m)) + 3 * np.eye(m)
        # Rows in a random order (the same solution): small leading pivots make the
        # elimination pivot.
        order = np.concatenate([rng.permutation(nb), np.arange(nb, m)])
        d, r, f = d[order], r[order], f[order]
        s, sigma, rho = rng.uniform(0.5, 2.0), rng.uniform(0.1, 1.0), rng.normal()
        d_rows = tuple(tuple(row) for row in d)
        ey, y = kernel._border_solve(nb, s, sigma, rho, tuple(r), tuple(e), tuple(f), d_rows)
        schur = d[:nb, :nb] - np.outer(f[:nb], e[:nb]) * sigma / s
        want = np.linalg.solve(schur, -r[:nb] - f[:nb] * rho / s) if nb else np.zeros(0)
        # Tolerance: the Schur matrices are well conditioned (condition < 100, a diagonally
        # dominant matrix with its rows permuted), so the two eliminations differ by at most a
        # few hundred ulps.
        np.testing.assert_allclose(y[:nb], want, rtol=1e-12, atol=1e-13)
        assert not any(y[nb:])
        assert ey == pytest.approx(float(e[:nb] @ want), rel=1e-11, abs=1e-12)


@pytest.mark.parametrize("contact", CONTACTS)
def test_compiled_lateral_terms_match_the_spherical_elastic_block(contact):
    """The lateral wheel force H and its partials (``_lateral_terms``) against the block's
    ``lateral_force`` and ``lateral_partials``, at random states, to round-off as above."""
    model = _model("spherical_elastic_pendulum", EA_ROPE)
    block, k = model.block, model.block.size
    model_id, _, _, par, *_ = kernel._parameters(model)
    rng = np.random.default_rng(4)
    for _ in range(5):
        y, yd, ydd = (rng.normal(scale=0.3, size=k) for _ in range(3))
        row = _row(rng, True, contact)
        p = model.point(row, True)
        gdt, bdt2 = rng.uniform(1e-3, 1e-2), rng.uniform(1e-6, 1e-4)
        padded = [tuple(np.pad(w, (0, kernel.MAX_BLOCK - k))) for w in (y, yd, ydd)]
        force, alpha, e, f = kernel._lateral_terms(model_id, tuple(row), *padded, gdt, bdt2, par)
        h_b, h_y, res_b = block.lateral_partials(y, yd, ydd, p)
        scale = abs(force) + block.m * abs(p.bridge_acceleration)
        assert force == pytest.approx(float(block.lateral_force(y, yd, ydd, p)), rel=1e-12)
        assert alpha == pytest.approx(-h_b, rel=1e-12)
        e_ref = -sum(w * part for w, part in zip((1.0, gdt, bdt2), h_y, strict=True))
        np.testing.assert_allclose(np.array(e)[:k], e_ref, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(np.array(f)[:k], res_b, rtol=1e-12, atol=1e-12 * scale)
        assert not any(e[k:]) and not any(f[k:])
