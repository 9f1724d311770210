"""The compiled Newmark-Newton step loop: O(N) work per step, no allocation in the loop.

This is the fast path of :func:`cranedyn.simulate` (``simulation.integrator = "kernel"``). It
integrates exactly the equations and the step sequence of :mod:`cranedyn.solve.reference` (the same
predictors, the same exact Newton tangent, the same stopping test, the same restarts at motion
breakpoints) and is tested against it to round-off.

Why O(N): with φ, φ', φ'' the mode shapes at the trolley, every moving-mass term in the girder
block of the Newmark tangent is ``φ bᵀ`` with ``b = φ + γΔt 2vφ' + βΔt²(aφ' + v²φ'')``, and the
modal mass, damping and stiffness are diagonal, so the girder block is ``D + α φ bᵀ`` (a
rank-one update of a diagonal matrix; not symmetric). The payload adds bordering rows ``f bᵀ``
and columns ``φ eᵀ`` (one for the pendulum, two for the elastic pendulum). Sherman–Morrison
solves the girder block in O(N), and the Schur complement of the border is 1 × 1 or 2 × 2. The
shapes ``sin(iπx/L)``, ``cos(iπx/L)`` come from the angle-addition recurrence (a rotation,
stable), so each step costs two transcendental calls instead of 2N.

The step loop is one compiled function (``_run``) that allocates its work arrays once per
chunk of steps. numba is imported here and nowhere else; the rest of the package imports this
module only when a kernel run is requested, so ``import cranedyn`` stays light. Compiled code
is cached (``cache=True``) next to this file, or, where that is read-only, in numba's user
cache directory (``NUMBA_CACHE_DIR`` chooses another).

Adding a model
--------------
Every model of this family couples to the girder only through the girder acceleration under
the trolley ``Ẅ`` and the wheel load ``P``, and adds at most two border unknowns ``y``. A model
is therefore two scalar ``@njit`` functions and one integer id:

1. ``_<name>_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par)`` returns the wheel
   load ``P``, ``α = −∂P/∂Ẅ``, the border residuals ``r1, r2``, ``e_j = −dP/dy_j``,
   ``f_j = ∂r_j/∂Ẅ`` and ``d_ij = dr_i/dy_j``, where ``d/dy = ∂/∂ÿ + gdt ∂/∂ẏ + bdt2 ∂/∂y``
   (see the comment above ``_force_terms``); they must match ``models.<Model>.residual`` and
   ``.jacobians`` (the tests compare the two integrators to 1e-10).
2. ``_<name>_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par)`` returns swing angle, swing
   rate, wheel load (before the on-span mask) and rope tension, as ``models.<Model>.outputs``.
3. Give it the next id in :data:`MODEL_IDS` and its border size in :data:`BORDER`, add one
   branch to ``_terms`` and ``_outputs``, and extend :func:`_parameters` if it needs more
   constants in ``par`` (a tuple of floats; index it with the ``P_*`` constants).
4. Add it to the model lists of ``tests/test_kernel.py``: the equivalence tests then cover it.

A model with more than two border unknowns needs a larger Schur solve in ``_run``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import CranedynError, SimulationError
from ..result import STEP_EXTREMES, STOP_STATE, stop_threshold
from .reference import Drive, NewmarkSettings, Trajectory, output_rows

#: model name -> integer id used by the compiled dispatchers
MODEL_IDS: dict[str, int] = {"force": 0, "mass": 1, "pendulum": 2, "elastic_pendulum": 3}

# Positions in the parameter tuple ``par`` (a tuple of floats: no reference counting).
P_MB, P_M, P_MC, P_MP, P_L, P_G, P_EI = range(7)
P_K, P_CR = 7, 8  # elastic rope: axial stiffness k (N/m) and damping c (N s/m)

#: columns of the history rows, in the order of :data:`cranedyn.result.VARIABLES`
HISTORY_COLUMNS = (
    "trolley_position",
    "trolley_velocity",
    "trolley_acceleration",
    "midspan_deflection",
    "trolley_deflection",
    "swing_angle",
    "swing_rate",
    "wheel_load",
    "rope_tension",
    "midspan_moment",
)

# Layout of the running-extremes vector (every step, not only the kept rows).
E_MAX_MID, E_T_MAX_MID, E_MAX_THETA, E_RESIDUAL, E_MAX_ACC = range(5)
E_MAX_WHEEL, E_MIN_WHEEL, E_MAX_ROPE, E_MAX_TROLLEY, E_MAX_MOMENT = range(5, 10)
E_STOP_ANGLE, E_STOP_RATE, E_STOP_WDOT = range(10, 13)  # the state at the stop (not extremes)

#: summary key of each entry of the running-extremes vector
EXTREME_KEYS = STEP_EXTREMES

#: compiler options: cached; division by zero gives inf as in numpy (caught by the finiteness
#: test) instead of raising; and only the fast-math flags that let LLVM reorder and vectorise
#: the O(N) sums and fuse multiply-adds (~25 % faster, round-off level changes). The others
#: ("nnan", "ninf", "nsz", "arcp") are left out: with them an overflowing run was no longer
#: reported as diverged at the same step as the reference.
_JIT = {
    "cache": True,
    "error_model": "numpy",
    "fastmath": {"reassoc", "contract"},
}

# Kernel status codes.
OK, DIVERGED, NO_CONVERGENCE = 0, 1, 2

#: steps per chunk: the motion is sampled one chunk at a time, so memory does not grow with
#: the duration (a chunk's Drive and its temporaries are a few MB)
CHUNK_STEPS = 1 << 14


# -- the models: scalar functions only ------------------------------------------------------
# Every model in this family couples to the girder only through the girder acceleration under
# the trolley, Ẅ = φᵀq̈ + h. Its girder rows are m_b(q̈ + 2ζωq̇ + ω²q) − φ P, with P the wheel
# load, and it may add up to two border unknowns y (θ for the pendulum). A model therefore is
# one scalar function returning, for given Ẅ, a and border state (y, ẏ, ÿ):
#
#   P        the wheel load (N)
#   alpha    −∂P/∂Ẅ (kg)
#   r1, r2   the border residuals
#   e1, e2   −∂P/∂y_j, combined with the Newmark weights (∂/∂ÿ + γΔt ∂/∂ẏ + βΔt² ∂/∂y)
#   f1, f2   ∂r_j/∂Ẅ
#   dij      ∂r_i/∂y_j, combined with the Newmark weights
#
# and a second one returning the outputs (swing angle, swing rate, wheel load, rope tension).
# Scalars in, scalars out: no arrays cross the call, so the model adds no reference counting.


@njit(**_JIT)
def _force_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par):
    mg = par[P_M] * par[P_G]
    return mg, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(**_JIT)
def _force_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par):
    return 0.0, 0.0, par[P_M] * par[P_G], par[P_MP] * par[P_G]


@njit(**_JIT)
def _mass_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par):
    m = par[P_M]
    return m * (par[P_G] - w_dd), m, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(**_JIT)
def _mass_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par):
    g = par[P_G]
    return 0.0, 0.0, par[P_M] * (g - w_dd), par[P_MP] * (g - w_dd)


@njit(**_JIT)
def _pendulum_terms(w_dd, a, th, y2, thd, yd2, thdd, ydd2, gdt, bdt2, par):
    # models.Pendulum.residual and .jacobians, written for the single border unknown θ.
    m, mp, l, g = par[P_M], par[P_MP], par[P_L], par[P_G]
    s, c = np.sin(th), np.cos(th)
    load = m * (g - w_dd) + mp * l * (thdd * s + thd**2 * c)
    r1 = mp * l * (l * thdd + a * c + (g - w_dd) * s)
    e1 = -mp * l * (s + gdt * (2 * thd * c) + bdt2 * (thdd * c - thd**2 * s))
    f1 = -mp * l * s
    d11 = mp * l**2 + bdt2 * (mp * l * (-a * s + (g - w_dd) * c))
    return load, m, r1, 0.0, e1, 0.0, f1, 0.0, d11, 0.0, 0.0, 0.0


@njit(**_JIT)
def _pendulum_outputs(w_dd, a, th, y2, thd, yd2, thdd, ydd2, par):
    m, mp, l, g = par[P_M], par[P_MP], par[P_L], par[P_G]
    s, c = np.sin(th), np.cos(th)
    load = m * (g - w_dd) + mp * l * (thdd * s + thd**2 * c)
    return th, thd, load, mp * (g * c - a * s - w_dd * c + l * thd**2)


@njit(**_JIT)
def _elastic_terms(w_dd, a, st, th, std, thd, stdd, thdd, gdt, bdt2, par):
    # models.ElasticPendulum.residual and .jacobians for the border unknowns (s, θ).
    m, mp, g, kr, cr = par[P_M], par[P_MP], par[P_G], par[P_K], par[P_CR]
    rho = par[P_L] + st
    s, c = np.sin(th), np.cos(th)
    load = m * (g - w_dd) - mp * (stdd * c - 2 * std * thd * s - rho * thdd * s - rho * thd**2 * c)
    e1 = -(-mp * c + gdt * (2 * mp * thd * s) + bdt2 * (mp * (thdd * s + thd**2 * c)))
    e2 = -(
        mp * rho * s
        + gdt * (mp * (2 * std * s + 2 * rho * thd * c))
        + bdt2 * (mp * (stdd * s + 2 * std * thd * c + rho * thdd * c - rho * thd**2 * s))
    )
    r1 = mp * (stdd - rho * thd**2 + a * s + (w_dd - g) * c) + kr * st + cr * std
    force = rho * thdd + 2 * std * thd + a * c + (g - w_dd) * s
    r2 = mp * rho * force
    f1 = mp * c
    f2 = -mp * rho * s
    d11 = mp + gdt * cr + bdt2 * (kr - mp * thd**2)
    d12 = gdt * (-2 * mp * rho * thd) + bdt2 * (mp * (a * c - (w_dd - g) * s))
    d21 = gdt * (2 * mp * rho * thd) + bdt2 * (mp * (force + rho * thdd))
    d22 = mp * rho**2 + gdt * (2 * mp * rho * std) + bdt2 * (mp * rho * (-a * s + (g - w_dd) * c))
    return load, m, r1, r2, e1, e2, f1, f2, d11, d12, d21, d22


@njit(**_JIT)
def _elastic_outputs(w_dd, a, st, th, std, thd, stdd, thdd, par):
    m, mp, g = par[P_M], par[P_MP], par[P_G]
    rho = par[P_L] + st
    s, c = np.sin(th), np.cos(th)
    load = m * (g - w_dd) - mp * (stdd * c - 2 * std * thd * s - rho * thdd * s - rho * thd**2 * c)
    return th, thd, load, par[P_K] * st + par[P_CR] * std


@njit(**_JIT)
def _terms(model, w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par):
    """Dispatch :data:`MODEL_IDS` -> the model's coupling terms."""
    if model == 0:
        return _force_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par)
    if model == 1:
        return _mass_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par)
    if model == 2:
        return _pendulum_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par)
    return _elastic_terms(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par)


@njit(**_JIT)
def _outputs(model, w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par):
    """Dispatch :data:`MODEL_IDS` -> (swing angle, swing rate, wheel load, rope tension)."""
    if model == 0:
        return _force_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par)
    if model == 1:
        return _mass_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par)
    if model == 2:
        return _pendulum_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par)
    return _elastic_outputs(w_dd, a, y1, y2, yd1, yd2, ydd1, ydd2, par)


# Inlined into the step loop (numba IR inlining), so the arrays it reads add no call and no
# reference counting there.
@njit(inline="always", **_JIT)
def _border(u, v, a, n, nb):
    """The border unknowns (y1, y2), rates and accelerations after the n girder coordinates;
    0 where the model has fewer than two."""
    y1 = u[n] if nb > 0 else 0.0
    yd1 = v[n] if nb > 0 else 0.0
    ydd1 = a[n] if nb > 0 else 0.0
    y2 = u[n + 1] if nb > 1 else 0.0
    yd2 = v[n + 1] if nb > 1 else 0.0
    ydd2 = a[n + 1] if nb > 1 else 0.0
    return y1, y2, yd1, yd2, ydd1, ydd2


# -- the step loop ----------------------------------------------------------------------------
# One function on purpose: numba reference-counts every array passed to a compiled call, and at
# ~20 such calls per step that bookkeeping would cost more than the arithmetic. The model
# functions above take and return scalars only, so they add none.
@njit(**_JIT)
def _run(
    model, nb, linear, par, tz, w2, k, s_mid, c_mid,
    t, x, v, a_start, a_end, on_span, restart,
    first_row, last_row, every, stop_row, gamma, beta, tol, max_iter,
    u, vel, acc, extremes, iterations, rows_h, rows_state, counters, info,
):  # fmt: skip
    """Integrate the steps of one chunk of the grid, carrying ``(u, vel, acc)`` in place.

    ``first_row`` is the global index of ``t[0]``, ``last_row`` that of the run's final grid
    point; every ``every``-th row and the last are written to ``rows_h`` (time and
    :data:`HISTORY_COLUMNS`) and ``rows_state`` (u, and vel and acc if it has room), and the
    running ``extremes`` are updated at every row. On failure ``counters[1]`` holds the status
    code, ``counters[2]`` the local step and ``info[0]`` the last ``|Δü|``.
    """
    n = k.size
    dof = u.size
    mb, ei = par[P_MB], par[P_EI]
    keep = rows_state.shape[1]
    # Work arrays: allocated once per chunk, never inside the step loop.
    phi = np.empty(n)
    dphi = np.empty(n)
    ddphi = np.empty(n)
    dinv = np.empty(n)
    z = np.empty(n)
    b = np.empty(n)
    hq = np.empty(n)
    hk = np.empty(n)
    delta = np.empty(dof)
    new = np.empty(dof)
    u_pred = np.empty(dof)
    v_pred = np.empty(dof)
    u_new = np.empty(dof)
    v_new = np.empty(dof)
    d_gdt, d_bdt2 = -1.0, -1.0  # the Newmark weights that dinv holds D⁻¹ for
    j_out = counters[0]
    for step in range(t.size - 1):
        row = first_row + step
        # Phase 0, only at a breakpoint: ü from the equations of motion with the step's right
        # limits. R is affine in ü, so this is one solve with the mass matrix (the tangent with
        # zero Newmark weights) from ü = 0. Phase 1: the Newmark step itself.
        for phase in range(0 if restart[step] else 1, 2):
            if phase == 0:
                xp, vp, ap = x[step], v[step], a_start[step]
                gdt, bdt2, iters, lin = 0.0, 0.0, 1, True
                for i in range(dof):
                    u_pred[i] = u[i]
                    v_pred[i] = vel[i]
                    new[i] = 0.0
            else:
                xp, vp, ap = x[step + 1], v[step + 1], a_end[step]
                dt = t[step + 1] - t[step]
                gdt, bdt2, iters, lin = gamma * dt, beta * (dt * dt), max_iter, linear
                half, gdt1 = (0.5 - beta) * (dt * dt), (1 - gamma) * dt
                for i in range(dof):
                    u_pred[i] = u[i] + dt * vel[i] + half * acc[i]
                    v_pred[i] = vel[i] + gdt1 * acc[i]
                    new[i] = acc[i]
            # φ, φ', φ'' at xp by the angle-addition recurrence (zero off the span).
            # With φ_1 = sin(kx) exactly 0 every φ_i is 0: the load is then off the girder
            # (models.LoadPoint.on_span tests φ != 0 in the same way).
            loaded = False
            if on_span[step]:
                s1, c1 = np.sin(k[0] * xp), np.cos(k[0] * xp)
                loaded = s1 != 0.0
                sn, cn = s1, c1
                for i in range(n):
                    phi[i] = sn
                    dphi[i] = k[i] * cn
                    ddphi[i] = -(k[i] * k[i]) * sn
                    sn, cn = sn * c1 + cn * s1, cn * c1 - sn * s1
            else:
                for i in range(n):
                    phi[i] = 0.0
                    dphi[i] = 0.0
                    ddphi[i] = 0.0
            # The step-constant parts of the tangent. D = m_b(1 + γΔt 2ζω + βΔt²ω²) is the
            # diagonal of the girder block (it changes only with Δt); z = D⁻¹φ;
            # b = φ + γΔt 2vφ' + βΔt²(aφ' + v²φ'') = dẄ/dq̈ along the Newmark update; σ = bᵀz.
            if gdt != d_gdt or bdt2 != d_bdt2:
                for i in range(n):
                    dinv[i] = 1.0 / (mb + gdt * (mb * tz[i]) + bdt2 * (mb * w2[i]))
                d_gdt, d_bdt2 = gdt, bdt2
            # hq, hk: Ẅ = φᵀq̈ + hqᵀq̇ + hkᵀq, with hq = 2vφ' and hk = aφ' + v²φ''.
            sigma = 0.0
            for i in range(n):
                hq[i] = 2 * vp * dphi[i]
                hk[i] = ap * dphi[i] + vp * vp * ddphi[i]
                z[i] = phi[i] * dinv[i]
                b[i] = phi[i] + gdt * hq[i] + bdt2 * hk[i]
                sigma += b[i] * z[i]
            converged = False
            for it in range(1, iters + 1):
                for i in range(dof):
                    u_new[i] = u_pred[i] + bdt2 * new[i]
                    v_new[i] = v_pred[i] + gdt * new[i]
                # Ẅ = φᵀq̈ + 2v φ'ᵀq̇ + (aφ' + v²φ'')ᵀq, then the model's coupling terms.
                direct, first, second = 0.0, 0.0, 0.0
                for i in range(n):
                    direct += phi[i] * new[i]
                    first += hq[i] * v_new[i]
                    second += hk[i] * u_new[i]
                w_dd = direct + (first + second)
                y1, y2, yd1, yd2, ydd1, ydd2 = _border(u_new, v_new, new, n, nb)
                load, alpha, r1, r2, e1, e2, f1, f2, d11, d12, d21, d22 = _terms(
                    model, w_dd, ap, y1, y2, yd1, yd2, ydd1, ydd2, gdt, bdt2, par
                )
                # S δ = −R with S = [[D + α φ bᵀ, φ eᵀ], [f bᵀ, d]]: w = D⁻¹(−R_q), ρ = bᵀw,
                # s = 1 + ασ. Sherman–Morrison: (D + αφbᵀ)⁻¹φ = z/s, bᵀ(D + αφbᵀ)⁻¹(−R_q) = ρ/s;
                # the border solves its Schur complement (d − f eᵀ σ/s) y = −R_y − f ρ/s, and
                # δ_q = w − z (αρ + eᵀy)/s.
                rho = 0.0
                for i in range(n):
                    r = mb * (new[i] + tz[i] * v_new[i] + w2[i] * u_new[i]) - phi[i] * load
                    delta[i] = -r * dinv[i]
                    rho += b[i] * delta[i]
                s = 1.0 + alpha * sigma
                ey = 0.0
                if nb == 1:
                    y = (-r1 - f1 * rho / s) / (d11 - f1 * e1 * sigma / s)
                    delta[n] = y
                    ey = e1 * y
                elif nb == 2:
                    a11 = d11 - f1 * e1 * sigma / s
                    a12 = d12 - f1 * e2 * sigma / s
                    a21 = d21 - f2 * e1 * sigma / s
                    a22 = d22 - f2 * e2 * sigma / s
                    g1 = -r1 - f1 * rho / s
                    g2 = -r2 - f2 * rho / s
                    det = a11 * a22 - a12 * a21
                    ya = (g1 * a22 - a12 * g2) / det
                    yb = (a11 * g2 - a21 * g1) / det
                    delta[n] = ya
                    delta[n + 1] = yb
                    ey = e1 * ya + e2 * yb
                factor = (alpha * rho + ey) / s
                for i in range(n):
                    delta[i] -= z[i] * factor
                finite = True
                big_delta = 0.0
                big_new = 0.0
                for i in range(dof):
                    new[i] += delta[i]
                    finite = finite and np.isfinite(new[i])
                    big_delta = max(big_delta, abs(delta[i]))
                    big_new = max(big_new, abs(new[i]))
                if phase == 1:
                    iterations[step] = it
                info[0] = big_delta
                if not finite:
                    counters[0], counters[1], counters[2] = j_out, DIVERGED, step
                    return
                if lin or big_delta <= tol * (1 + big_new):
                    converged = True
                    break
            if not converged:
                counters[0], counters[1], counters[2] = j_out, NO_CONVERGENCE, step
                return
            for i in range(dof):
                acc[i] = new[i]
            if phase == 0:
                if row != 0:
                    continue  # a restart records nothing, except the initial state (row 0)
                rec, tp = 0, t[0]
            else:
                for i in range(dof):
                    u[i] = u_pred[i] + bdt2 * acc[i]
                    vel[i] = v_pred[i] + gdt * acc[i]
                rec, tp = row + 1, t[step + 1]
            # -- outputs at grid point `rec`: running extremes, and the row if it is kept --
            direct, first, second = 0.0, 0.0, 0.0
            mid, under, curvature = 0.0, 0.0, 0.0
            for i in range(n):
                direct += phi[i] * acc[i]
                first += hq[i] * vel[i]
                second += hk[i] * u[i]
                mid += u[i] * s_mid[i]
                under += phi[i] * u[i]
                curvature += u[i] * c_mid[i]
            w_dd = direct + (first + second)
            y1, y2, yd1, yd2, ydd1, ydd2 = _border(u, vel, acc, n, nb)
            angle, rate, wheel, rope = _outputs(model, w_dd, ap, y1, y2, yd1, yd2, ydd1, ydd2, par)
            if not loaded:
                wheel = 0.0
            moment = ei * curvature
            theta = abs(angle)
            # Strict comparison keeps the first occurrence, as numpy's argmax does.
            if mid > extremes[E_MAX_MID]:
                extremes[E_MAX_MID] = mid
                extremes[E_T_MAX_MID] = tp
            extremes[E_MAX_THETA] = max(extremes[E_MAX_THETA], theta)
            if rec >= stop_row:
                extremes[E_RESIDUAL] = max(extremes[E_RESIDUAL], theta)
            if rec == stop_row:
                extremes[E_STOP_ANGLE] = angle
                extremes[E_STOP_RATE] = rate
                w_d = 0.0  # Ẇ = φᵀq̇ + v φ'ᵀq under the trolley
                for i in range(n):
                    w_d += phi[i] * vel[i] + vp * dphi[i] * u[i]
                extremes[E_STOP_WDOT] = w_d
            extremes[E_MAX_ACC] = max(extremes[E_MAX_ACC], abs(ap))
            extremes[E_MAX_WHEEL] = max(extremes[E_MAX_WHEEL], wheel)
            extremes[E_MIN_WHEEL] = min(extremes[E_MIN_WHEEL], wheel)
            extremes[E_MAX_ROPE] = max(extremes[E_MAX_ROPE], rope)
            extremes[E_MAX_TROLLEY] = max(extremes[E_MAX_TROLLEY], under)
            extremes[E_MAX_MOMENT] = max(extremes[E_MAX_MOMENT], moment)
            if rec % every == 0 or rec == last_row:
                rows_h[j_out, 0] = tp
                rows_h[j_out, 1] = xp
                rows_h[j_out, 2] = vp
                rows_h[j_out, 3] = ap
                rows_h[j_out, 4] = mid
                rows_h[j_out, 5] = under
                rows_h[j_out, 6] = angle
                rows_h[j_out, 7] = rate
                rows_h[j_out, 8] = wheel
                rows_h[j_out, 9] = rope
                rows_h[j_out, 10] = moment
                for i in range(dof):
                    rows_state[j_out, 0, i] = u[i]
                    if keep == 3:
                        rows_state[j_out, 1, i] = vel[i]
                        rows_state[j_out, 2, i] = acc[i]
                j_out += 1
    counters[0], counters[1] = j_out, OK


# -- Python side --------------------------------------------------------------------------------
#: number of border unknowns (beyond the N girder coordinates) of each model id
BORDER = {0: 0, 1: 0, 2: 1, 3: 2}


def _parameters(model):
    """Id, border size, linearity and constant arrays of a crane model (:mod:`cranedyn.model`)."""
    if model.name not in MODEL_IDS:
        raise CranedynError(
            f"simulation.model = {model.name!r} has no compiled kernel yet (kernels exist for "
            f"{', '.join(MODEL_IDS)}); set simulation.integrator = 'reference'"
        )
    model_id = MODEL_IDS[model.name]
    girder = model.girder
    par = np.zeros(9)
    par[P_MB], par[P_M], par[P_MC], par[P_MP] = model.m_b, model.m, model.m_c, model.m_p
    par[P_L], par[P_G], par[P_EI] = model.l, model.g, girder.flexural_rigidity
    par[P_K], par[P_CR] = getattr(model, "k", 0.0), getattr(model, "c", 0.0)
    k = np.ascontiguousarray(girder.wavenumbers)
    kx = np.multiply.outer(girder.length / 2, k)  # as girder.deflection and girder.moment do
    return (
        model_id,
        BORDER[model_id],
        bool(model.linear),
        tuple(float(p) for p in par),
        2 * model.zeta * model.omega,
        model.omega**2,
        k,
        np.sin(kx),
        k**2 * np.sin(kx),
    )


@dataclass
class KernelRun:
    """What :func:`run` returns: the kept rows, and extremes over every step.

    Attributes
    ----------
    rows : ndarray of int, shape (m,)
        Grid indices of the kept rows (see :func:`output_rows`).
    time : ndarray, shape (m,)
        Their times (s).
    histories : dict of str to ndarray, shape (m,)
        The physical time histories (:data:`HISTORY_COLUMNS`) at the kept rows.
    u : ndarray, shape (m, n_dof)
        The state at the kept rows (modal coordinates first).
    extremes : dict
        Summary values over every step, keyed by summary key (:data:`EXTREME_KEYS`).
    newton_iterations : int
        Newton iterations of the whole run.
    """

    rows: np.ndarray
    time: np.ndarray
    histories: dict[str, np.ndarray]
    u: np.ndarray
    extremes: dict
    newton_iterations: int


def _fail(code: int, time: float, delta: float, settings: NewmarkSettings):
    """Raise the same SimulationError as the reference integrator."""
    if code == DIVERGED:
        raise SimulationError(
            f"the solution diverged at t = {time:.6g} s (non-finite acceleration); reduce "
            "simulation.dt",
            time,
        )
    raise SimulationError(
        f"Newton did not converge at t = {time:.6g} s: |Δü| = {delta:.3g} after "
        f"{settings.max_iter} iterations; reduce simulation.dt or raise "
        "simulation.max_newton_iter",
        time,
    )


def _new_extremes() -> np.ndarray:
    e = np.full(len(EXTREME_KEYS), -np.inf)
    e[E_T_MAX_MID] = 0.0
    e[E_MIN_WHEEL] = np.inf
    e[E_STOP_ANGLE : E_STOP_WDOT + 1] = np.nan
    return e


def run(
    model,
    motion,
    grid,
    span: float,
    u0: np.ndarray,
    v0: np.ndarray,
    settings: NewmarkSettings,
    output_every: int = 1,
    stop_time: float | None = None,
    progress=None,
    chunk_steps: int = CHUNK_STEPS,
) -> KernelRun:
    """Integrate over a time grid, building its points and sampling the motion one chunk at
    a time: memory is the kept rows plus one chunk, whatever the duration.

    Parameters
    ----------
    model : CraneModel
    motion : TrolleyMotion
    grid : TimeGrid
        The time grid (:class:`cranedyn.motion.TimeGrid`).
    span : float
        Girder length L (m).
    u0, v0 : ndarray, shape (n_dof,)
        Initial state.
    settings : NewmarkSettings
    output_every : int
        Keep every k-th grid point (and the last) in the output.
    stop_time : float or None
        The trolley's stop time (s): the state there is recorded (:data:`STOP_STATE`), and
        ``max_abs_swing_after_stop_rad`` is the largest |θ| from there on. None (or later than
        the run) makes them None.
    progress : callable, optional
        ``progress(done_steps, total_steps)``, called after each chunk.
    chunk_steps : int
        Steps per chunk of sampled motion.

    Raises
    ------
    SimulationError
        As :func:`cranedyn.solve.reference.integrate`, with the same message.
    """
    model_id, nb, linear, par, tz, w2, k, s_mid, c_mid = _parameters(model)
    n = grid.n_steps
    every = int(output_every)
    rows = output_rows(n, every)
    duration = grid.duration
    stops = stop_time is not None and stop_time <= duration
    # The same "after the stop" test as Result.summary; the row is found chunk by chunk.
    threshold = stop_threshold(stop_time, duration) if stops else np.inf
    stop_row = n + 1
    rows_h = np.empty((len(rows), 1 + len(HISTORY_COLUMNS)))
    rows_state = np.empty((len(rows), 1, model.n_dof))
    extremes = _new_extremes()
    counters = np.zeros(3, dtype=np.int64)
    info = np.zeros(1)
    u, vel, acc = np.array(u0, float), np.array(v0, float), np.zeros(model.n_dof)
    iterations = np.zeros(min(chunk_steps, n), dtype=np.int64)
    total_iterations = 0
    for lo in range(0, n, chunk_steps):
        hi = min(lo + chunk_steps, n)
        t = grid.points(lo, hi + 1)
        drive = Drive.sample(motion, t, span)
        # Drive.sample marks its first step as a restart; only a real breakpoint is one.
        drive.restart[0] = lo == 0 or bool(np.isin(t[0], motion.breakpoints))
        if stop_row > n and t[-1] >= threshold:
            stop_row = lo + int(np.searchsorted(t, threshold, side="left"))
        _run(
            model_id, nb, linear, par, tz, w2, k, s_mid, c_mid,
            drive.t, drive.x, drive.v, drive.a_start, drive.a_end, drive.on_span, drive.restart,
            lo, n, every, stop_row, settings.gamma, settings.beta, settings.tol, settings.max_iter,
            u, vel, acc, extremes, iterations, rows_h, rows_state, counters, info,
        )  # fmt: skip
        if counters[1] != OK:
            step = int(counters[2])
            _fail(int(counters[1]), float(drive.t[step + 1]), float(info[0]), settings)
        total_iterations += int(iterations[: hi - lo].sum())
        if progress is not None:
            progress(hi, n)
    summary = dict(zip(EXTREME_KEYS, (float(e) for e in extremes), strict=True))
    if not stops:
        for key in ("max_abs_swing_after_stop_rad", *STOP_STATE):
            summary[key] = None
    return KernelRun(
        rows=rows,
        time=rows_h[:, 0],
        histories={name: rows_h[:, j + 1] for j, name in enumerate(HISTORY_COLUMNS)},
        u=rows_state[:, 0, :],
        extremes=summary,
        newton_iterations=total_iterations,
    )


def integrate(
    model, drive: Drive, u0: np.ndarray, v0: np.ndarray, settings: NewmarkSettings
) -> Trajectory:
    """Drop-in replacement of :func:`cranedyn.solve.reference.integrate` on a pre-sampled drive.

    Returns every step, like the reference; :func:`run` is the memory-lean path.
    """
    model_id, nb, linear, par, tz, w2, k, s_mid, c_mid = _parameters(model)
    n, dof = drive.n_steps, model.n_dof
    rows_h = np.empty((n + 1, 1 + len(HISTORY_COLUMNS)))
    rows_state = np.empty((n + 1, 3, dof))
    counters = np.zeros(3, dtype=np.int64)
    info = np.zeros(1)
    iterations = np.zeros(n, dtype=np.int64)
    u, vel, acc = np.array(u0, float), np.array(v0, float), np.zeros(dof)
    _run(
        model_id, nb, linear, par, tz, w2, k, s_mid, c_mid,
        drive.t, drive.x, drive.v, drive.a_start, drive.a_end, drive.on_span,
        np.asarray(drive.restart, dtype=bool),
        0, n, 1, n + 1, settings.gamma, settings.beta, settings.tol, settings.max_iter,
        u, vel, acc, _new_extremes(), iterations, rows_h, rows_state, counters, info,
    )  # fmt: skip
    if counters[1] != OK:
        step = int(counters[2])
        _fail(int(counters[1]), float(drive.t[step + 1]), float(info[0]), settings)
    return Trajectory(rows_state[:, 0], rows_state[:, 1], rows_state[:, 2], iterations)
