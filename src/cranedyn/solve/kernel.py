"""The compiled Newmark-Newton step loop: O(N) work per step, no allocation in the loop.

This is the fast path of :func:`cranedyn.simulate` (``simulation.integrator = "kernel"``). It
integrates exactly the equations and the step sequence of :mod:`cranedyn.solve.reference` (the same
predictors, the same exact Newton tangent, the same stopping test, the same restarts at motion
breakpoints) and is tested against it to round-off.

The module has three parts: the payload blocks (scalar ``@njit`` functions, one pair per
model: the compiled twins of :mod:`cranedyn.model.payloads`), the girder loop ``_run`` that
knows only the girder and the bordered solve, and the Python driver.

Why O(N): with φ, φ', φ'' the mode shapes at the trolley, every moving-mass term in the girder
block of the Newmark tangent is ``φ bᵀ`` with ``b = φ + γΔt 2vφ' + βΔt²(aφ' + v²φ'')``, and the
modal mass, damping and stiffness are diagonal, so the girder block is ``D + α φ bᵀ`` (a
rank-one update of a diagonal matrix; not symmetric). The payload block adds k <= 4 bordering
rows ``f bᵀ`` and columns ``φ eᵀ`` and its own k × k block ``d``. Sherman–Morrison solves the
girder block in O(N), and the k × k Schur complement of the border is solved directly. The
shapes ``sin(iπx/L)``, ``cos(iπx/L)`` come from the angle-addition recurrence (a rotation,
stable), so each step costs two transcendental calls instead of 2N.

The step loop is one compiled function (``_run``) that allocates its work arrays once per
chunk of steps. numba is imported here, in :mod:`cranedyn.solve.sampling` (the drive of a
chunk) and in :mod:`cranedyn.solve.jit_cache` (the cache set-up), which only this module
imports; the rest of the package imports this
module only when a kernel run is requested, so ``import cranedyn`` stays light. Compiled code
is cached (``cache=True``) next to this file, or, where that is read-only, in numba's user
cache directory (``NUMBA_CACHE_DIR`` chooses another). numba keys that cache on this file
alone; :mod:`cranedyn.solve.jit_cache` adds to the key the source of every module whose
compiled functions the kernel calls (the sampling) and the value of every constant its
compiled code reads (the drive's columns), so that an edit to any of them recompiles and an
unchanged tree loads.

Adding a payload block
----------------------
Write, next to the blocks below (the contract is docs/model.md, "Payload blocks"):

1. ``_<name>_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)``: for the girder acceleration under
   the trolley ``w_dd``, the drive row ``dv`` (a tuple in the order of
   :data:`cranedyn.model.drive.DRIVE_COLUMNS`: ``dv[D_A]`` is the trolley's acceleration) and
   the block's unknowns, rates and accelerations ``y, yd, ydd`` (tuples of :data:`MAX_BLOCK`
   floats, zero past its k), return ``(P, α, r, e, f, d)``: the wheel load, ``α = −∂P/∂Ẅ``, the
   residual ``r[i]``, ``e[j] = −dP/dy_j``, ``f[i] = ∂r_i/∂Ẅ`` and ``d[i][j] = dr_i/dy_j``,
   where ``d/dy = ∂/∂ÿ + gdt ∂/∂ẏ + bdt2 ∂/∂y`` (the Newmark weights); r, e, f are tuples of
   MAX_BLOCK floats and d a tuple of MAX_BLOCK such tuples, zero past k (``Z4``, ``Z44``). They
   must match ``load``, ``residual`` and ``partials`` of the block in
   :mod:`cranedyn.model.payloads` (``tests/test_payload_blocks.py`` compares them).
2. ``_<name>_outputs(w_dd, dv, y, yd, ydd, par)``: return the tuple of :data:`BLOCK_OUTPUTS`
   (six floats, the drive force and the payload's depth below the trolley included), as the
   block's ``outputs``. A block with events (``EVENTS``) also has
   ``_<name>_events(w_dd, dv, y, yd, ydd, par) -> (c, i)``: its largest event function and
   that function's index (``-inf, -1`` when none is active), and a branch in ``_events``.
   A block with a rope reads the hoist's length ``par[P_L] + dv[D_DL]``, its rates
   ``dv[D_LD]``, ``dv[D_LDD]`` and the mass left after a release ``_payload_mass(dv, par)``.
3. Give it the next id in :data:`MODEL_IDS` and one branch in ``_terms`` and ``_outputs``; if it
   needs constants of its own, list them in :data:`BLOCK_CONSTANTS` (they arrive in
   ``par[P_X:]``).
4. Add it to the model lists of ``tests/test_kernel.py``: the equivalence tests then cover it.

Floats and tuples only cross into a block: numba reference-counts every array passed to a
compiled call, and at every Newton iteration that bookkeeping costs more than the block's
arithmetic (measured: array arguments made the loop 30-50 % slower).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numba.cpython.unsafe.tuple import tuple_setitem

from ..errors import CranedynError, SimulationError, not_finite
from ..model.drive import (
    D_A,
    D_DL,
    D_GROUNDED,
    D_LD,
    D_LDD,
    D_RELEASED,
    D_SLACK,
    D_V,
    D_X,
    D_Y,
    D_YD,
    D_YDD,
    DRIVE_COLUMNS,
    PLANAR_WIDTH,
)
from ..result import SPATIAL_EXTREMES, STEP_EXTREMES, STOP_STATE, stop_threshold
from .events import locate
from .jit_cache import follow_dependencies
from .reference import Drive, NewmarkSettings, Trajectory, output_rows
from .sampling import _fill, _grid_points, compiled_motion, sample_into

#: model name -> integer id used by the compiled dispatchers
MODEL_IDS: dict[str, int] = {
    "force": 0,
    "mass": 1,
    "pendulum": 2,
    "elastic_pendulum": 3,
    "spherical_pendulum": 4,
    "spherical_elastic_pendulum": 5,
}

#: the largest number of unknowns a payload block may add (the border's size)
MAX_BLOCK = 4

# Positions in the parameter tuple ``par`` (a tuple of floats: no reference counting): the
# girder's, those every block shares, then ``par[P_X:]``, the block's own constants.
P_MB, P_EI = 0, 1
P_M, P_MC, P_MP, P_L, P_G = range(2, 7)
P_X = 7
N_PAR = P_X + 5
#: model name -> names of the block's own constants (attributes of the payload block), which
#: fill ``par[P_X], par[P_X + 1], ...`` in this order
BLOCK_CONSTANTS: dict[str, tuple[str, ...]] = {
    "elastic_pendulum": ("k", "c", "ea"),
    "spherical_elastic_pendulum": ("k", "c", "ea"),
}
# elastic rope: axial stiffness k (N/m) at l(0), damping c (N s/m), and n EA (N) when k
# follows the rope length (k = n EA / l(t); 0 for a fixed k)
P_K, P_CR, P_EA = P_X, P_X + 1, P_X + 2

#: what a block's ``_outputs`` returns, in this order
BLOCK_OUTPUTS = (
    "swing_angle",
    "swing_rate",
    "wheel_load",
    "rope_tension",
    "drive_force",
    "payload_depth",
)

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
    "rope_length",
    "load_height",
    "drive_force",
    # the spatial run's (cranedyn.result.SPATIAL_VARIABLES): a planar run's rows stop before
    "bridge_position",
    "bridge_velocity",
    "bridge_acceleration",
    "swing_angle_y",
    "swing_rate_y",
    "lateral_midspan_deflection",
    "lateral_wheel_force",
    "bridge_drive_force",
    "lateral_midspan_moment",
)
#: the history columns of a planar run (no bridge, no spherical swing)
PLANAR_HISTORY_COLUMNS = HISTORY_COLUMNS[: HISTORY_COLUMNS.index("bridge_position")]

# Layout of the running-extremes vector (every step, not only the kept rows).
E_MAX_MID, E_T_MAX_MID, E_MAX_THETA, E_RESIDUAL, E_MAX_ACC = range(5)
E_MAX_WHEEL, E_MIN_WHEEL, E_MAX_ROPE, E_MAX_TROLLEY, E_MAX_MOMENT = range(5, 10)
E_STOP_ANGLE, E_STOP_RATE, E_STOP_WDOT = range(10, 13)  # the state at the stop (not extremes)
E_MAX_MOMENT_CORRECTED, E_MIN_X, E_MAX_X = range(13, 16)  # cranedyn.result.DESIGN_EXTREMES
E_MIN_ROPE, E_MAX_DRIVE = 16, 17
# cranedyn.result.SPATIAL_EXTREMES (dropped from the summary of a planar run)
E_MAX_THETA_Y, E_STOP_ANGLE_Y, E_STOP_RATE_Y, E_MAX_BRIDGE_ACC, E_MAX_BRIDGE_FORCE = range(18, 23)
E_MAX_LATERAL, E_MAX_LATERAL_MOMENT = 23, 24

#: summary key of each entry of the running-extremes vector
EXTREME_KEYS = (*STEP_EXTREMES, *SPATIAL_EXTREMES)

#: compiler options: cached; division by zero gives inf as in numpy (caught by the finiteness
#: test) instead of raising; and only the fast-math flags that let LLVM reorder and vectorise
#: the O(N) sums and fuse multiply-adds (~25 % faster, round-off level changes). The others
#: ("nnan", "ninf", "nsz", "arcp") are left out: with them an overflowing run was no longer
#: reported as diverged at the same step as the reference. Every option numba would otherwise
#: inherit from a compiled caller (fastmath, error_model, forceinline) is said explicitly.
_JIT = {
    "cache": True,
    "error_model": "numpy",
    "fastmath": {"reassoc", "contract"},
    "forceinline": False,
}
#: the blocks and the loop's helpers, inlined by LLVM into every compiled caller, so that no
#: call to them is left. numba compiles each function into a library of its own and gives
#: every caller a copy of each callee, optimised again with the caller; with "reassoc" and
#: "contract" the copy may sum or fuse in another order than the callee's own library. A call
#: left in the caller ran the callee's own library in a process that had compiled it, but the
#: caller's copy in one that loaded the caller from numba's cache: the elastic rope's runs
#: differed in the last bits between a fresh compile and the cache
#: (benchmarks/fresh_vs_cached.py; tests/test_jit_options.py keeps every fast-math callee
#: inlined).
_HELPER = {**_JIT, "forceinline": True}
#: the blocks' dispatchers and the loop's array helpers: numba copies their code into the
#: caller's before compiling it (no call, no reference counting)
_INLINE = {**_JIT, "inline": "always"}

#: clears a double's sign bit in its int64 bit pattern (|x| for the Newton test's maxima)
ABS_BITS = np.int64(0x7FFFFFFFFFFFFFFF)

# Kernel status codes.
OK, DIVERGED, NO_CONVERGENCE, NOT_FINITE, EVENT = 0, 1, 2, 3, 4
#: event tests of ``_run``: none, stop before a step whose end fires one, or only report the
#: end's largest event function in ``info[1]`` (and its index in ``info[2]``)
NO_EVENTS, STOP_AT_EVENT, REPORT_EVENTS = 0, 1, 2

#: steps per chunk: the motion is sampled one chunk at a time, so memory does not grow with
#: the duration (a chunk's Drive, nine drive columns at start and end, and its temporaries
#: are a few MB; 8192 steps keep a one-hour run under 200 MB with the hoist columns)
CHUNK_STEPS = 1 << 13


# -- the payload blocks ---------------------------------------------------------------------
# Every block couples to the girder only through the girder acceleration under the trolley,
# Ẅ = φᵀq̈ + h: the girder rows are m_b(q̈ + 2ζωq̇ + ω²q) − φ P with P the wheel load, and the
# block adds its k unknowns y (θ for the pendulum) after the girder's. A block is two scalar
# functions; everything crosses the call as floats and tuples of floats, so nothing is
# reference-counted (arrays would be, at every Newton iteration). They take
#
#   w_dd            the girder acceleration under the trolley Ẅ (m/s²)
#   dv              the drive row, a tuple of len(DRIVE_COLUMNS) floats (dv[D_A] = a)
#   y, yd, ydd      the block's unknowns, rates and accelerations: tuples of MAX_BLOCK floats,
#                   zero past the block's k
#   gdt, bdt2       the Newmark weights γΔt, βΔt² (both 0 in the restart solve)
#   par             the constants (P_*)
#
# and ``_<name>_terms`` returns ``(P, alpha, r, e, f, d)``:
#
#   P        the wheel load (N)
#   alpha    −∂P/∂Ẅ (kg)
#   r[i]     the block's residuals                                      (MAX_BLOCK floats)
#   e[j]     −dP/dy_j, d/dy = ∂/∂ÿ + γΔt ∂/∂ẏ + βΔt² ∂/∂y                (MAX_BLOCK floats)
#   f[i]     ∂r_i/∂Ẅ                                                     (MAX_BLOCK floats)
#   d[i][j]  dr_i/dy_j, with the same Newmark weights          (MAX_BLOCK tuples of MAX_BLOCK)
#
# padded with zeros past k (Z4, Z44). ``_<name>_outputs`` returns the tuple of
# :data:`BLOCK_OUTPUTS` (the wheel load before the on-span mask).
Z4 = (0.0,) * MAX_BLOCK
Z44 = (Z4,) * MAX_BLOCK


@njit(**_HELPER)
def _payload_mass(dv, par):
    """The payload mass left after any release (kg): ``m_p − released``."""
    return par[P_MP] - dv[D_RELEASED]


@njit(**_HELPER)
def _force_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    return (par[P_MC] + _payload_mass(dv, par)) * par[P_G], 0.0, Z4, Z4, Z4, Z44


@njit(**_HELPER)
def _force_outputs(w_dd, dv, y, yd, ydd, par):
    mp = _payload_mass(dv, par)
    m, g = par[P_MC] + mp, par[P_G]
    return 0.0, 0.0, m * g, mp * g, m * dv[D_A], par[P_L] + dv[D_DL]


@njit(**_HELPER)
def _mass_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    m = par[P_MC] + _payload_mass(dv, par)
    return m * (par[P_G] - w_dd), m, Z4, Z4, Z4, Z44


@njit(**_HELPER)
def _mass_outputs(w_dd, dv, y, yd, ydd, par):
    mp = _payload_mass(dv, par)
    m, g = par[P_MC] + mp, par[P_G]
    return 0.0, 0.0, m * (g - w_dd), mp * (g - w_dd), m * dv[D_A], par[P_L] + dv[D_DL]


@njit(**_HELPER)
def _pendulum_state(w_dd, dv, y, yd, ydd, par):
    """The pendulum's inputs and state at one step: ``(m_c, g, m_p, a, l, l̇, l̈, θ, θ̇, θ̈,
    sinθ, cosθ, P)`` with P the wheel load (payloads.PendulumBlock.load)."""
    mc, g = par[P_MC], par[P_G]
    mp = _payload_mass(dv, par)
    a, l, ld, ldd = dv[D_A], par[P_L] + dv[D_DL], dv[D_LD], dv[D_LDD]
    th, thd, thdd = y[0], yd[0], ydd[0]
    s, c = np.sin(th), np.cos(th)
    load = (mc + mp) * (g - w_dd) + mp * (l * (thdd * s + thd**2 * c) + 2 * ld * thd * s - ldd * c)
    return mc, g, mp, a, l, ld, ldd, th, thd, thdd, s, c, load


@njit(**_HELPER)
def _pendulum_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    # payloads.PendulumBlock, written for the single unknown θ, with the hoist's l(t).
    mc, g, mp, a, l, ld, ldd, th, thd, thdd, s, c, load = _pendulum_state(w_dd, dv, y, yd, ydd, par)
    r1 = mp * l * (l * thdd + 2 * ld * thd + a * c + (g - w_dd) * s)
    e1 = -mp * (
        l * s
        + gdt * (2 * l * thd * c + 2 * ld * s)
        + bdt2 * (l * (thdd * c - thd**2 * s) + 2 * ld * thd * c + ldd * s)
    )
    f1 = -mp * l * s
    d11 = mp * l**2 + gdt * (2 * mp * l * ld) + bdt2 * (mp * l * (-a * s + (g - w_dd) * c))
    return (
        load,
        mc + mp,
        (r1, 0.0, 0.0, 0.0),
        (e1, 0.0, 0.0, 0.0),
        (f1, 0.0, 0.0, 0.0),
        ((d11, 0.0, 0.0, 0.0), Z4, Z4, Z4),
    )


@njit(**_HELPER)
def _pendulum_outputs(w_dd, dv, y, yd, ydd, par):
    mc, g, mp, a, l, ld, ldd, th, thd, thdd, s, c, load = _pendulum_state(w_dd, dv, y, yd, ydd, par)
    tension = mp * (g * c - a * s - w_dd * c + l * thd**2 - ldd)
    return th, thd, load, tension, mc * a - tension * s, l * c


@njit(**_HELPER)
def _rope_spring(dv, par, l):
    """The rope's effective stiffness k (N/m) and damping c (N s/m) in the step: n EA / l (or
    the fixed k) and c while taut, both 0 while slack."""
    taut = 1.0 - dv[D_SLACK]
    k = par[P_K] if par[P_EA] == 0.0 else par[P_EA] / l
    return taut * k, taut * par[P_CR]


@njit(**_HELPER)
def _elastic_state(w_dd, dv, y, yd, ydd, par):
    """The elastic rope's inputs and state at one step: ``(m_c, g, m_p, a, k, c, s, θ, ṡ, θ̇,
    θ̈, ρ, ρ̇, ρ̈, sinθ, cosθ, P)`` with k, c the rope's in the step (0 while slack) and P the
    wheel load (payloads.ElasticRopeBlock.load)."""
    mc, g = par[P_MC], par[P_G]
    mp = _payload_mass(dv, par)
    a, l, ld, ldd = dv[D_A], par[P_L] + dv[D_DL], dv[D_LD], dv[D_LDD]
    kr, cr = _rope_spring(dv, par, l)
    st, th, std, thd, stdd, thdd = y[0], y[1], yd[0], yd[1], ydd[0], ydd[1]
    rho, rhod, rhodd = l + st, ld + std, ldd + stdd
    s, c = np.sin(th), np.cos(th)
    if dv[D_GROUNDED] > 0.0:
        load = mc * (g - w_dd) + kr * st + cr * std
    else:
        load = (mc + mp) * (g - w_dd) - mp * (
            rhodd * c - 2 * rhod * thd * s - rho * thdd * s - rho * thd**2 * c
        )
    return mc, g, mp, a, kr, cr, st, th, std, thd, thdd, rho, rhod, rhodd, s, c, load


@njit(**_HELPER)
def _elastic_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    # payloads.ElasticRopeBlock for the unknowns (s, θ), with the hoist's l(t), the slack
    # rope and the grounded load.
    mc, g, mp, a, kr, cr, st, th, std, thd, thdd, rho, rhod, rhodd, s, c, load = _elastic_state(
        w_dd, dv, y, yd, ydd, par
    )
    if dv[D_GROUNDED] > 0.0:
        # on the floor: Ẅ + ρ̈ = 0, θ̈ = 0, P = m_c (g − Ẅ) + T
        return (
            load,
            mc,
            (mp * (rhodd + w_dd), mp * rho**2 * thdd, 0.0, 0.0),
            (-(gdt * cr + bdt2 * kr), 0.0, 0.0, 0.0),
            (mp, 0.0, 0.0, 0.0),
            ((mp, 0.0, 0.0, 0.0), (bdt2 * (2 * mp * rho * thdd), mp * rho**2, 0.0, 0.0), Z4, Z4),
        )
    e1 = -(-mp * c + gdt * (2 * mp * thd * s) + bdt2 * (mp * (thdd * s + thd**2 * c)))
    e2 = -(
        mp * rho * s
        + gdt * (mp * (2 * rhod * s + 2 * rho * thd * c))
        + bdt2 * (mp * (rhodd * s + 2 * rhod * thd * c + rho * thdd * c - rho * thd**2 * s))
    )
    r1 = mp * (rhodd - rho * thd**2 + a * s + (w_dd - g) * c) + kr * st + cr * std
    force = rho * thdd + 2 * rhod * thd + a * c + (g - w_dd) * s
    r2 = mp * rho * force
    f1 = mp * c
    f2 = -mp * rho * s
    d11 = mp + gdt * cr + bdt2 * (kr - mp * thd**2)
    d12 = gdt * (-2 * mp * rho * thd) + bdt2 * (mp * (a * c - (w_dd - g) * s))
    d21 = gdt * (2 * mp * rho * thd) + bdt2 * (mp * (force + rho * thdd))
    d22 = mp * rho**2 + gdt * (2 * mp * rho * rhod) + bdt2 * (mp * rho * (-a * s + (g - w_dd) * c))
    return (
        load,
        mc + mp,
        (r1, r2, 0.0, 0.0),
        (e1, e2, 0.0, 0.0),
        (f1, f2, 0.0, 0.0),
        ((d11, d12, 0.0, 0.0), (d21, d22, 0.0, 0.0), Z4, Z4),
    )


@njit(**_HELPER)
def _elastic_outputs(w_dd, dv, y, yd, ydd, par):
    mc, g, mp, a, kr, cr, st, th, std, thd, thdd, rho, rhod, rhodd, s, c, load = _elastic_state(
        w_dd, dv, y, yd, ydd, par
    )
    tension = kr * st + cr * std
    return th, thd, load, tension, mc * a - tension * s, rho * c


@njit(**_HELPER)
def _elastic_events(w_dd, dv, y, yd, ydd, par):
    """payloads.ElasticRopeBlock.events: (largest event function, its index)."""
    mp = _payload_mass(dv, par)
    kr, cr = _rope_spring(dv, par, par[P_L] + dv[D_DL])
    taut = dv[D_SLACK] == 0.0
    best, which = -np.inf, -1
    if taut and dv[D_GROUNDED] > 0.0:
        best, which = kr * y[0] + cr * yd[0] - mp * par[P_G], 0
    if taut and -y[0] > best:
        best, which = -y[0], 1
    if not taut and y[0] > best:
        best, which = y[0], 2
    return best, which


@njit(**_HELPER)
def _spherical_state(w_dd, dv, y, yd, ydd, par):
    """The spherical block's inputs at one step: ``(m_c, m_p, l, l̇, l̈, a, b, G, sinθx,
    cosθx, sinθy, cosθy, θ̇x, θ̇y, θ̈x, θ̈y, P)`` with ``G = g − Ẅ`` and P the wheel load
    (payloads.SphericalPendulumBlock.load)."""
    mc, mp = par[P_MC], _payload_mass(dv, par)
    l, ld, ldd = par[P_L] + dv[D_DL], dv[D_LD], dv[D_LDD]
    a, b = dv[D_A], dv[D_YDD]
    sx, cx, sy, cy = np.sin(y[0]), np.cos(y[0]), np.sin(y[1]), np.cos(y[1])
    dx, dy, ax, ay = yd[0], yd[1], ydd[0], ydd[1]
    grav = par[P_G] - w_dd
    rel = sx * cy * ax + cx * sy * ay + cx * cy * (dx * dx + dy * dy) - 2 * sx * sy * dx * dy
    hoist = 2 * ld * (sx * cy * dx + cx * sy * dy) - ldd * cx * cy
    load = (mc + mp) * grav + mp * (l * rel + hoist)
    return mc, mp, l, ld, ldd, a, b, grav, sx, cx, sy, cy, dx, dy, ax, ay, load


@njit(**_HELPER)
def _spherical_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    # payloads.SphericalPendulumBlock for the unknowns (θx, θy), with the hoist's l(t).
    mc, mp, l, ld, ldd, a, b, grav, sx, cx, sy, cy, dx, dy, ax, ay, load = _spherical_state(
        w_dd, dv, y, yd, ydd, par
    )
    k = mp * l
    spin = dx * dx + dy * dy
    c2y = cy * cy - sy * sy
    along_x, along_y = cx * cy * dx - sx * sy * dy, cx * cy * dy - sx * sy * dx
    r1 = k * (
        l * cy * cy * ax - 2 * l * cy * sy * dx * dy + 2 * ld * cy * cy * dx
        + a * cx * cy + grav * sx * cy
    )  # fmt: skip
    r2 = k * (l * ay + l * sy * cy * dx * dx + 2 * ld * dy - a * sx * sy + b * cy + grav * cx * sy)
    e1 = -(
        k * sx * cy
        + gdt * (2 * k * along_x + 2 * mp * ld * sx * cy)
        + bdt2
        * (
            k * (cx * cy * ax - sx * sy * ay - sx * cy * spin - 2 * cx * sy * dx * dy)
            + mp * (2 * ld * along_x + ldd * sx * cy)
        )
    )
    e2 = -(
        k * cx * sy
        + gdt * (2 * k * along_y + 2 * mp * ld * cx * sy)
        + bdt2
        * (
            k * (-sx * sy * ax + cx * cy * ay - cx * sy * spin - 2 * sx * cy * dx * dy)
            + mp * (2 * ld * along_y + ldd * cx * sy)
        )
    )
    f1, f2 = -k * sx * cy, -k * cx * sy
    d11 = k * (
        l * cy * cy
        + gdt * (-2 * l * cy * sy * dy + 2 * ld * cy * cy)
        + bdt2 * (-a * sx * cy + grav * cx * cy)
    )
    d12 = k * (
        gdt * (-2 * l * cy * sy * dx)
        + bdt2
        * (
            -2 * l * cy * sy * ax - 2 * l * c2y * dx * dy - 4 * ld * cy * sy * dx
            - a * cx * sy - grav * sx * sy
        )
    )  # fmt: skip
    d21 = k * (gdt * (2 * l * sy * cy * dx) + bdt2 * (-a * cx * sy - grav * sx * sy))
    d22 = k * (
        l + gdt * (2 * ld) + bdt2 * (l * c2y * dx * dx - a * sx * cy - b * sy + grav * cx * cy)
    )
    return (
        load,
        mc + mp,
        (r1, r2, 0.0, 0.0),
        (e1, e2, 0.0, 0.0),
        (f1, f2, 0.0, 0.0),
        ((d11, d12, 0.0, 0.0), (d21, d22, 0.0, 0.0), Z4, Z4),
    )


@njit(**_HELPER)
def _spherical_outputs(w_dd, dv, y, yd, ydd, par):
    mc, mp, l, ld, ldd, a, b, grav, sx, cx, sy, cy, dx, dy, ax, ay, load = _spherical_state(
        w_dd, dv, y, yd, ydd, par
    )
    rope = mp * (grav * cx * cy - a * sx * cy - b * sy + l * (cy * cy * dx * dx + dy * dy) - ldd)
    # the trolley drive pulls against the rope's x-component T sinθx cosθy
    return y[0], dx, load, rope, mc * a - rope * sx * cy, l * cx * cy


@njit(**_HELPER)
def _spherical_elastic_state(w_dd, dv, y, yd, ydd, par):
    """The spherical elastic rope's inputs and state at one step: ``(m_c, m_p, g, a, b, k, c,
    ρ, ρ̇, ρ̈, (s_x, c_x, s_y, c_y), (θ̇x, θ̇y, θ̈x, θ̈y), P)`` with k, c the rope's in the
    step (0 while slack) and P the wheel load (payloads.SphericalElasticRopeBlock.load)."""
    mc, g = par[P_MC], par[P_G]
    mp = _payload_mass(dv, par)
    a, b, l, ld, ldd = dv[D_A], dv[D_YDD], par[P_L] + dv[D_DL], dv[D_LD], dv[D_LDD]
    kr, cr = _rope_spring(dv, par, l)
    rho, rhod, rhodd = l + y[0], ld + yd[0], ldd + ydd[0]
    sx, cx, sy, cy = np.sin(y[1]), np.cos(y[1]), np.sin(y[2]), np.cos(y[2])
    dx, dy, ax, ay = yd[1], yd[2], ydd[1], ydd[2]
    if dv[D_GROUNDED] > 0.0:
        load = mc * (g - w_dd) + kr * y[0] + cr * yd[0]
    else:
        jerk = sx * cy * ax + cx * sy * ay + cx * cy * (dx * dx + dy * dy) - 2 * sx * sy * dx * dy
        depth_acc = rhodd * cx * cy - 2 * rhod * (sx * cy * dx + cx * sy * dy) - rho * jerk
        load = (mc + mp) * (g - w_dd) - mp * depth_acc
    return mc, mp, g, a, b, kr, cr, rho, rhod, rhodd, (sx, cx, sy, cy), (dx, dy, ax, ay), load


@njit(**_HELPER)
def _spherical_elastic_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    # payloads.SphericalElasticRopeBlock for the unknowns (s, θx, θy), with the hoist's l(t),
    # the slack rope and the grounded load.
    mc, mp, g, a, b, kr, cr, rho, rhod, rhodd, trig, rates, load = _spherical_elastic_state(
        w_dd, dv, y, yd, ydd, par
    )
    sx, cx, sy, cy = trig
    dx, dy, ax, ay = rates
    if dv[D_GROUNDED] > 0.0:
        # on the floor: Ẅ + ρ̈ = 0, θ̈x = θ̈y = 0, P = m_c (g − Ẅ) + T
        m2 = mp * rho * rho
        return (
            load,
            mc,
            (mp * (rhodd + w_dd), m2 * ax, m2 * ay, 0.0),
            (-(gdt * cr + bdt2 * kr), 0.0, 0.0, 0.0),
            (mp, 0.0, 0.0, 0.0),
            (
                (mp, 0.0, 0.0, 0.0),
                (bdt2 * (2 * mp * rho * ax), m2, 0.0, 0.0),
                (bdt2 * (2 * mp * rho * ay), 0.0, m2, 0.0),
                Z4,
            ),
        )
    grav = g - w_dd
    spin = dx * dx + dy * dy
    cy2 = cy * cy
    sc = sy * cy
    c2y = cy2 - sy * sy
    jerk = sx * cy * ax + cx * sy * ay + cx * cy * spin - 2 * sx * sy * dx * dy
    h_x, h_y = cx * cy * dx - sx * sy * dy, cx * cy * dy - sx * sy * dx
    j_x = cx * cy * ax - sx * sy * ay - sx * cy * spin - 2 * cx * sy * dx * dy
    j_y = -sx * sy * ax + cx * cy * ay - cx * sy * spin - 2 * sx * cy * dx * dy
    e1 = -mp * (-cx * cy + gdt * (2 * (sx * cy * dx + cx * sy * dy)) + bdt2 * jerk)
    e2 = -mp * (
        rho * sx * cy
        + gdt * (2 * rhod * sx * cy + 2 * rho * h_x)
        + bdt2 * (rhodd * sx * cy + 2 * rhod * h_x + rho * j_x)
    )
    e3 = -mp * (
        rho * cx * sy
        + gdt * (2 * rhod * cx * sy + 2 * rho * h_y)
        + bdt2 * (rhodd * cx * sy + 2 * rhod * h_y + rho * j_y)
    )
    radial = cy2 * dx * dx + dy * dy
    r1 = mp * (rhodd - rho * radial + a * sx * cy + b * sy + (w_dd - g) * cx * cy)
    r1 += kr * y[0] + cr * yd[0]
    fx = rho * cy2 * ax - 2 * rho * sc * dx * dy + 2 * rhod * cy2 * dx + a * cx * cy
    fx += grav * sx * cy
    fy = rho * ay + rho * sc * dx * dx + 2 * rhod * dy - a * sx * sy + b * cy + grav * cx * sy
    mr = mp * rho
    d11 = mp + gdt * cr + bdt2 * (kr - mp * radial)
    d12 = gdt * (-2 * mr * cy2 * dx) + bdt2 * (mp * (a * cx * cy + grav * sx * cy))
    d13 = gdt * (-2 * mr * dy) + bdt2 * (mp * (2 * rho * sc * dx * dx - a * sx * sy + b * cy
                                                + grav * cx * sy))  # fmt: skip
    d21 = gdt * (2 * mr * cy2 * dx) + bdt2 * (mp * (fx + rho * (cy2 * ax - 2 * sc * dx * dy)))
    d22 = mr * rho * cy2 + gdt * (mr * (2 * rhod * cy2 - 2 * rho * sc * dy))
    d22 += bdt2 * (mr * (-a * sx * cy + grav * cx * cy))
    d23 = gdt * (-2 * mr * rho * sc * dx) + bdt2 * (
        mr * (-2 * rho * sc * ax - 2 * rho * c2y * dx * dy - 4 * rhod * sc * dx - a * cx * sy
              - grav * sx * sy)
    )  # fmt: skip
    d31 = gdt * (2 * mr * dy) + bdt2 * (mp * (fy + rho * (ay + sc * dx * dx)))
    d32 = gdt * (2 * mr * rho * sc * dx) + bdt2 * (mr * (-a * cx * sy - grav * sx * sy))
    d33 = mr * rho + gdt * (2 * mr * rhod)
    d33 += bdt2 * (mr * (rho * c2y * dx * dx - a * sx * cy - b * sy + grav * cx * cy))
    return (
        load,
        mc + mp,
        (r1, mr * fx, mr * fy, 0.0),
        (e1, e2, e3, 0.0),
        (mp * cx * cy, -mr * sx * cy, -mr * cx * sy, 0.0),
        ((d11, d12, d13, 0.0), (d21, d22, d23, 0.0), (d31, d32, d33, 0.0), Z4),
    )


@njit(**_HELPER)
def _spherical_elastic_outputs(w_dd, dv, y, yd, ydd, par):
    mc, mp, g, a, b, kr, cr, rho, rhod, rhodd, trig, rates, load = _spherical_elastic_state(
        w_dd, dv, y, yd, ydd, par
    )
    sx, cx, sy, cy = trig
    tension = kr * y[0] + cr * yd[0]
    # the trolley drive pulls against the rope's x-component T sinθx cosθy
    return y[1], yd[1], load, tension, mc * a - tension * sx * cy, rho * cx * cy


@njit(**_INLINE)
def _terms(model, w_dd, dv, y, yd, ydd, gdt, bdt2, par):
    """Dispatch :data:`MODEL_IDS` -> the block's ``(P, α, r, e, f, d)``."""
    if model == 0:
        return _force_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)
    if model == 1:
        return _mass_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)
    if model == 2:
        return _pendulum_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)
    if model == 3:
        return _elastic_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)
    if model == 4:
        return _spherical_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)
    return _spherical_elastic_terms(w_dd, dv, y, yd, ydd, gdt, bdt2, par)


@njit(**_INLINE)
def _outputs(model, w_dd, dv, y, yd, ydd, par):
    """Dispatch :data:`MODEL_IDS` -> the block's outputs (:data:`BLOCK_OUTPUTS`)."""
    if model == 0:
        return _force_outputs(w_dd, dv, y, yd, ydd, par)
    if model == 1:
        return _mass_outputs(w_dd, dv, y, yd, ydd, par)
    if model == 2:
        return _pendulum_outputs(w_dd, dv, y, yd, ydd, par)
    if model == 3:
        return _elastic_outputs(w_dd, dv, y, yd, ydd, par)
    if model == 4:
        return _spherical_outputs(w_dd, dv, y, yd, ydd, par)
    return _spherical_elastic_outputs(w_dd, dv, y, yd, ydd, par)


@njit(**_INLINE)
def _events(model, w_dd, dv, y, yd, ydd, par):
    """Dispatch :data:`MODEL_IDS` -> the block's largest event function and its index
    (``-inf, -1`` for a block without events)."""
    if model == 3 or model == 5:  # the stretch is the first unknown of both
        return _elastic_events(w_dd, dv, y, yd, ydd, par)
    return -np.inf, -1


# -- the lateral girder's coupling (model/lateral.py) -----------------------------------------
# With lateral modes the block also returns the lateral wheel force H (the trolley's horizontal
# force on the girder, +y), which loads the lateral rows m_b(r̈ + 2ζω ṙ + ω² r) + m_b c Ÿ − ψ H,
# for the trolley's lateral acceleration b = Ÿ + V̈ that it reads in the drive column Ÿ
# (_with_lateral). ``_lateral_terms`` returns ``(H, α_l, e_l, f_l)``: α_l = −∂H/∂b,
# e_l[j] = −dH/dy_j (the Newmark weights as in ``_terms``), f_l[i] = ∂r_i/∂b. Only the spherical
# block swings across the girder (the scenario allows lateral modes with it alone).
@njit(**_HELPER)
def _spherical_lateral_terms(dv, y, yd, ydd, gdt, bdt2, par):
    # model.lateral.lateral_wheel_force and lateral_partials, with the hoist's l(t)
    mp = _payload_mass(dv, par)
    l, ld, ldd = par[P_L] + dv[D_DL], dv[D_LD], dv[D_LDD]
    k = mp * l
    sy, cy = np.sin(y[1]), np.cos(y[1])
    dy, ay = yd[1], ydd[1]
    m = par[P_MC] + mp
    force = -m * dv[D_YDD] - (k * (cy * ay - sy * dy * dy) + mp * (2 * ld * cy * dy + ldd * sy))
    e2 = -(
        -k * cy
        + gdt * (2 * k * sy * dy - 2 * mp * ld * cy)
        + bdt2 * (k * (sy * ay + cy * dy * dy) + mp * (2 * ld * sy * dy - ldd * cy))
    )
    return force, m, (0.0, e2, 0.0, 0.0), (0.0, k * cy, 0.0, 0.0)


@njit(**_HELPER)
def _spherical_elastic_lateral_terms(dv, y, yd, ydd, gdt, bdt2, par):
    # payloads.SphericalElasticRopeBlock.lateral_force and lateral_partials
    mc, b = par[P_MC], dv[D_YDD]
    if dv[D_GROUNDED] > 0.0:
        return -mc * b, mc, Z4, Z4
    mp = _payload_mass(dv, par)
    rho, rhod, rhodd = par[P_L] + dv[D_DL] + y[0], dv[D_LD] + yd[0], dv[D_LDD] + ydd[0]
    sy, cy = np.sin(y[2]), np.cos(y[2])
    dy, ay = yd[2], ydd[2]
    force = -(mc + mp) * b - mp * (rhodd * sy + 2 * rhod * cy * dy + rho * (cy * ay - sy * dy * dy))
    e1 = mp * (sy + gdt * (2 * cy * dy) + bdt2 * (cy * ay - sy * dy * dy))
    e3 = mp * (
        rho * cy
        + gdt * (2 * rhod * cy - 2 * rho * sy * dy)
        + bdt2 * (rhodd * cy - 2 * rhod * sy * dy - rho * (sy * ay + cy * dy * dy))
    )
    return force, mc + mp, (e1, 0.0, e3, 0.0), (mp * sy, 0.0, mp * rho * cy, 0.0)


@njit(**_INLINE)
def _lateral_terms(model, dv, y, yd, ydd, gdt, bdt2, par):
    """Dispatch :data:`MODEL_IDS` -> the block's ``(H, α_l, e_l, f_l)`` (zero: no swing across)."""
    if model == 4:
        return _spherical_lateral_terms(dv, y, yd, ydd, gdt, bdt2, par)
    if model == 5:
        return _spherical_elastic_lateral_terms(dv, y, yd, ydd, gdt, bdt2, par)
    return 0.0, 0.0, Z4, Z4


@njit(**_INLINE)
def _with_lateral(dv, v_dd):
    """The drive row ``dv`` with the lateral girder's acceleration under the trolley ``v_dd``
    added to Ÿ: the trolley's lateral acceleration, which the block reads as b."""
    return tuple_setitem(dv, D_YDD, dv[D_YDD] + v_dd)


@njit(**_INLINE)
def _fold_lateral(r, d, e_l, f_l, sigma_s, rho_s):
    """The lateral rows eliminated from the block's: ``r + f_l ρ_l/s_l`` and
    ``d − f_l e_lᵀ σ_l/s_l`` (Sherman–Morrison on the lateral modes, as on the vertical ones)."""
    rr = (
        r[0] + f_l[0] * rho_s, r[1] + f_l[1] * rho_s,
        r[2] + f_l[2] * rho_s, r[3] + f_l[3] * rho_s,
    )  # fmt: skip
    dd = (
        (d[0][0] - f_l[0] * e_l[0] * sigma_s, d[0][1] - f_l[0] * e_l[1] * sigma_s,
         d[0][2] - f_l[0] * e_l[2] * sigma_s, d[0][3] - f_l[0] * e_l[3] * sigma_s),
        (d[1][0] - f_l[1] * e_l[0] * sigma_s, d[1][1] - f_l[1] * e_l[1] * sigma_s,
         d[1][2] - f_l[1] * e_l[2] * sigma_s, d[1][3] - f_l[1] * e_l[3] * sigma_s),
        (d[2][0] - f_l[2] * e_l[0] * sigma_s, d[2][1] - f_l[2] * e_l[1] * sigma_s,
         d[2][2] - f_l[2] * e_l[2] * sigma_s, d[2][3] - f_l[2] * e_l[3] * sigma_s),
        (d[3][0] - f_l[3] * e_l[0] * sigma_s, d[3][1] - f_l[3] * e_l[1] * sigma_s,
         d[3][2] - f_l[3] * e_l[2] * sigma_s, d[3][3] - f_l[3] * e_l[3] * sigma_s),
    )  # fmt: skip
    return rr, dd


# Inlined into the step loop (numba IR inlining, straight-line code), so the arrays they read
# add no call and no reference counting there.
@njit(**_INLINE)
def _drive(dr, j):
    """Row ``j`` of the drive rows as a tuple, in the order of DRIVE_COLUMNS (one entry per
    column: extend it with the columns); rows without the bridge's (PLANAR_WIDTH columns, a
    run without a bridge) give zeros for them."""
    planar = (
        dr[j, D_X],
        dr[j, D_V],
        dr[j, D_A],
        dr[j, D_DL],
        dr[j, D_LD],
        dr[j, D_LDD],
        dr[j, D_RELEASED],
        dr[j, D_GROUNDED],
        dr[j, D_SLACK],
    )
    if dr.shape[1] == PLANAR_WIDTH:
        return (*planar, 0.0, 0.0, 0.0)
    return (*planar, dr[j, D_Y], dr[j, D_YD], dr[j, D_YDD])


@njit(**_INLINE)
def _padded(w, n):
    """``w[n:n + MAX_BLOCK]`` as a tuple, for a vector padded with zeros past the block."""
    return w[n], w[n + 1], w[n + 2], w[n + 3]


@njit(**_INLINE)
def _unknowns(w, n, nb):
    """The block's entries of a state vector ``w`` (after the n girder coordinates) as a tuple
    of MAX_BLOCK floats, zero past its ``nb``."""
    return (
        w[n] if nb > 0 else 0.0,
        w[n + 1] if nb > 1 else 0.0,
        w[n + 2] if nb > 2 else 0.0,
        w[n + 3] if nb > 3 else 0.0,
    )


# -- the girder loop ------------------------------------------------------------------------
@njit(**_HELPER)
def _border_elimination(nb, s, sigma, rho, r, e, f, d):
    """:func:`_border_solve` for four unknowns: Gaussian elimination with partial
    pivoting. A call of its own, with its own work array: only blocks that large pay for it."""
    a = np.zeros((MAX_BLOCK, MAX_BLOCK + 1))
    y = np.zeros(MAX_BLOCK)
    for i in range(nb):
        for jj in range(nb):
            a[i, jj] = d[i][jj] - f[i] * e[jj] * sigma / s
        a[i, nb] = -r[i] - f[i] * rho / s
    for col in range(nb):
        pivot = col
        for i in range(col + 1, nb):
            if abs(a[i, col]) > abs(a[pivot, col]):
                pivot = i
        if pivot != col:
            for jj in range(col, nb + 1):
                a[col, jj], a[pivot, jj] = a[pivot, jj], a[col, jj]
        for i in range(col + 1, nb):
            ratio = a[i, col] / a[col, col]
            for jj in range(col, nb + 1):
                a[i, jj] -= ratio * a[col, jj]
    for i in range(nb - 1, -1, -1):
        acc = a[i, nb]
        for jj in range(i + 1, nb):
            acc -= a[i, jj] * y[jj]
        y[i] = acc / a[i, i]
    return y[0], y[1], y[2], y[3]


@njit(**_INLINE)
def _border_solve(nb, s, sigma, rho, r, e, f, d):
    """The block's Newton update from its Schur complement ``(d − f eᵀ σ/s) y = −r − f ρ/s``:
    ``(eᵀy, y)``, y a tuple of MAX_BLOCK floats (zero past ``nb``). One to three unknowns by
    closed form, four by :func:`_border_elimination`."""
    if nb == 0:
        return 0.0, Z4
    if nb == 1:
        # multiplied through by s: one division instead of three
        y1 = (-r[0] * s - f[0] * rho) / (d[0][0] * s - f[0] * e[0] * sigma)
        return e[0] * y1, (y1, 0.0, 0.0, 0.0)
    if nb == 2:
        a11 = d[0][0] - f[0] * e[0] * sigma / s
        a12 = d[0][1] - f[0] * e[1] * sigma / s
        a21 = d[1][0] - f[1] * e[0] * sigma / s
        a22 = d[1][1] - f[1] * e[1] * sigma / s
        g1 = -r[0] - f[0] * rho / s
        g2 = -r[1] - f[1] * rho / s
        det = a11 * a22 - a12 * a21
        ya = (g1 * a22 - a12 * g2) / det
        yb = (a11 * g2 - a21 * g1) / det
        return e[0] * ya + e[1] * yb, (ya, yb, 0.0, 0.0)
    if nb == 3:
        # Cramer's rule on the 3 × 3 Schur complement (the spherical elastic rope): no work
        # array, no call; its matrices are mass-dominated and well conditioned
        w = sigma / s
        a11, a12, a13 = (
            d[0][0] - f[0] * e[0] * w,
            d[0][1] - f[0] * e[1] * w,
            d[0][2] - f[0] * e[2] * w,
        )
        a21, a22, a23 = (
            d[1][0] - f[1] * e[0] * w,
            d[1][1] - f[1] * e[1] * w,
            d[1][2] - f[1] * e[2] * w,
        )
        a31, a32, a33 = (
            d[2][0] - f[2] * e[0] * w,
            d[2][1] - f[2] * e[1] * w,
            d[2][2] - f[2] * e[2] * w,
        )
        g1, g2, g3 = -r[0] - f[0] * rho / s, -r[1] - f[1] * rho / s, -r[2] - f[2] * rho / s
        c11, c12, c13 = a22 * a33 - a23 * a32, a23 * a31 - a21 * a33, a21 * a32 - a22 * a31
        inv = 1.0 / (a11 * c11 + a12 * c12 + a13 * c13)
        y1 = (c11 * g1 + (a13 * a32 - a12 * a33) * g2 + (a12 * a23 - a13 * a22) * g3) * inv
        y2 = (c12 * g1 + (a11 * a33 - a13 * a31) * g2 + (a13 * a21 - a11 * a23) * g3) * inv
        y3 = (c13 * g1 + (a12 * a31 - a11 * a32) * g2 + (a11 * a22 - a12 * a21) * g3) * inv
        return e[0] * y1 + e[1] * y2 + e[2] * y3, (y1, y2, y3, 0.0)
    y = _border_elimination(nb, s, sigma, rho, r, e, f, d)
    ey = 0.0
    for i in range(nb):
        ey += e[i] * y[i]
    return ey, y


# One function on purpose: numba reference-counts every array passed to a compiled call, and at
# ~20 such calls per step that bookkeeping would cost more than the arithmetic. The blocks and
# helpers above are inlined into it, so they add none. Nothing here depends on the payload
# model beyond ``_terms``, ``_outputs`` and the border size ``nb``.
@njit(**_JIT)
def _run(
    block, nb, linear, par, tz, w2, k, s_mid, c_mid, c_static, span, lat,
    t, ds, de, on_span, restart,
    first_row, last_row, every, stop_row, gamma, beta, tol, max_iter, events_mode, initial_row,
    u, vel, acc, extremes, iterations, rows_h, rows_state, counters, info,
):  # fmt: skip
    """Integrate the steps of one chunk of the grid, carrying ``(u, vel, acc)`` in place, for
    the payload block ``block`` (:func:`block_tag`: each block compiles a loop of its own).

    ``ds`` and ``de`` are the drive rows (:data:`cranedyn.model.drive.DRIVE_COLUMNS`) at the
    start and the end of each step, shape (n, C). ``first_row`` is the global index of
    ``t[0]``, ``last_row`` that of the run's final grid point; every ``every``-th row and the
    last are written to ``rows_h`` (time and :data:`HISTORY_COLUMNS`) and ``rows_state`` (u, and
    vel and acc if it has room), and the running ``extremes`` are updated at every row. On
    failure ``counters[1]`` holds the status code, ``counters[2]`` the local step and
    ``info[0]`` the last ``|Δü|``. ``events_mode`` (:data:`NO_EVENTS`, ...) says what to do
    with the block's event functions at the end of each step (``EVENT``: the step is not
    committed); a restart at grid point ``initial_row`` records the initial state.
    """
    # the block's id, a constant of the compiled code (block_tag): the dispatch folds away
    model = len(block) - 1
    n = k.size
    dof = u.size
    mb, ei = par[P_MB], par[P_EI]
    keep = rows_state.shape[1]
    # A spatial run (a bridge, or the spherical block) has room for the spatial histories;
    # a planar run does none of their work.
    spatial = rows_h.shape[1] == 1 + len(HISTORY_COLUMNS)
    # The lateral modes (model/lateral.py): ``lat`` holds per mode 2ζω, ω², the inertia factor
    # c_j, sin(jπ/2) and the wavenumber (rows 0-4); their coordinates follow the block's.
    # (only the spherical blocks swing across the girder: for the others nl is the constant 0
    # and the compiled loop has no lateral work at all)
    nl = lat.shape[1] if model == 4 or model == 5 else 0
    o = n + nb
    nm = max(n, nl)
    # Work arrays: allocated once per chunk, never inside the step loop.
    phi = np.empty(nm)
    dphi = np.empty(nm)
    ddphi = np.empty(nm)
    dinv = np.empty(n)
    z = np.empty(n)
    b = np.empty(nm)
    hq = np.empty(nm)
    hk = np.empty(nm)
    dinvl = np.empty(nl)
    zl = np.empty(nl)
    delta = np.empty(dof)
    # The Newton iterate, padded with MAX_BLOCK zeros so that the block's unknowns are read
    # without a test of its size (_padded).
    new = np.zeros(dof + MAX_BLOCK)
    u_pred = np.empty(dof)
    v_pred = np.empty(dof)
    u_new = np.zeros(dof + MAX_BLOCK)
    v_new = np.zeros(dof + MAX_BLOCK)
    # the same memory as integers, for the maxima of the Newton test
    delta_bits = delta.view(np.int64)
    new_bits = new.view(np.int64)
    big = np.zeros(2)
    big_bits = big.view(np.int64)
    d_gdt, d_bdt2 = -1.0, -1.0  # the Newmark weights that dinv holds D⁻¹ for
    j_out = counters[0]
    for step in range(t.size - 1):
        row = first_row + step
        # Phase 0, only at a breakpoint: ü from the equations of motion with the step's right
        # limits (drive row ``ds``). R is affine in ü, so this is one solve with the mass matrix
        # (the tangent with zero Newmark weights) from ü = 0. Phase 1: the Newmark step itself,
        # with the step's left limits at its end (``de``).
        for phase in range(0 if restart[step] else 1, 2):
            dv = _drive(ds, step) if phase == 0 else _drive(de, step)
            xp, vp, ap = dv[D_X], dv[D_V], dv[D_A]
            if phase == 0:
                gdt, bdt2, iters, lin = 0.0, 0.0, 1, True
                for i in range(dof):
                    u_pred[i] = u[i]
                    v_pred[i] = vel[i]
                    new[i] = 0.0
            else:
                dt = t[step + 1] - t[step]
                gdt, bdt2, iters, lin = gamma * dt, beta * (dt * dt), max_iter, linear
                half, gdt1 = (0.5 - beta) * (dt * dt), (1 - gamma) * dt
                for i in range(dof):
                    u_pred[i] = u[i] + dt * vel[i] + half * acc[i]
                    v_pred[i] = vel[i] + gdt1 * acc[i]
                    new[i] = acc[i]
            # φ, φ', φ'' at xp by the angle-addition recurrence (zero off the span).
            # With φ_1 = sin(kx) exactly 0 every φ_i is 0: the load is then off the girder
            # (model.drive.LoadPoint.on_span tests φ != 0 in the same way).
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
                for i in range(n, nl):  # lateral modes beyond the vertical ones
                    phi[i] = sn
                    dphi[i] = lat[4, i] * cn
                    ddphi[i] = -(lat[4, i] * lat[4, i]) * sn
                    sn, cn = sn * c1 + cn * s1, cn * c1 - sn * s1
            else:
                for i in range(nm):
                    phi[i] = 0.0
                    dphi[i] = 0.0
                    ddphi[i] = 0.0
            # The step-constant parts of the tangent. D = m_b(1 + γΔt 2ζω + βΔt²ω²) is the
            # diagonal of the girder block (it changes only with Δt); z = D⁻¹φ;
            # b = φ + γΔt 2vφ' + βΔt²(aφ' + v²φ'') = dẄ/dq̈ along the Newmark update; σ = bᵀz.
            if gdt != d_gdt or bdt2 != d_bdt2:
                for i in range(n):
                    dinv[i] = 1.0 / (mb + gdt * (mb * tz[i]) + bdt2 * (mb * w2[i]))
                for i in range(nl):
                    dinvl[i] = 1.0 / (mb + gdt * (mb * lat[0, i]) + bdt2 * (mb * lat[1, i]))
                d_gdt, d_bdt2 = gdt, bdt2
            # hq, hk: Ẅ = φᵀq̈ + hqᵀq̇ + hkᵀq, with hq = 2vφ' and hk = aφ' + v²φ''.
            sigma = 0.0
            for i in range(n):
                hq[i] = 2 * vp * dphi[i]
                hk[i] = ap * dphi[i] + vp * vp * ddphi[i]
                z[i] = phi[i] * dinv[i]
                b[i] = phi[i] + gdt * hq[i] + bdt2 * hk[i]
                sigma += b[i] * z[i]
            # the lateral modes': the same shapes, so the same b (and σ_l = bᵀD_l⁻¹ψ)
            for i in range(n, nl):
                hq[i] = 2 * vp * dphi[i]
                hk[i] = ap * dphi[i] + vp * vp * ddphi[i]
                b[i] = phi[i] + gdt * hq[i] + bdt2 * hk[i]
            sigma_l = 0.0
            for i in range(nl):
                zl[i] = phi[i] * dinvl[i]
                sigma_l += b[i] * zl[i]
            converged = False
            # Ẅ at the iterate, its change bᵀδ_q in the last update, and the wheel load
            # linearised at the last iterate (for the iterations after the first, below).
            w_dd, b_delta, load_lin = 0.0, 0.0, 0.0
            for it in range(1, iters + 1):
                for i in range(n, dof):
                    u_new[i] = u_pred[i] + bdt2 * new[i]
                    v_new[i] = v_pred[i] + gdt * new[i]
                if it == 1:
                    # Ẅ = φᵀq̈ + 2v φ'ᵀq̇ + (aφ' + v²φ'')ᵀq, then the block's coupling terms.
                    direct, first, second = 0.0, 0.0, 0.0
                    for i in range(n):
                        direct += phi[i] * new[i]
                        first += hq[i] * (v_pred[i] + gdt * new[i])
                        second += hk[i] * (u_pred[i] + bdt2 * new[i])
                    w_dd = direct + (first + second)
                else:
                    w_dd += b_delta  # Ẅ is affine in q̈ along the Newmark update
                # V̈ = ψᵀr̈ + 2v ψ'ᵀṙ + (aψ' + v²ψ'')ᵀr: the block reads b = Ÿ + V̈
                v_dd = 0.0
                for i in range(nl):
                    v_dd += phi[i] * new[o + i] + (hq[i] * v_new[o + i] + hk[i] * u_new[o + i])
                dvb = _with_lateral(dv, v_dd)
                load, alpha, r_y, e_y, f_y, d_y = _terms(
                    model,
                    w_dd,
                    dvb,
                    _padded(u_new, n),
                    _padded(v_new, n),
                    _padded(new, n),
                    gdt,
                    bdt2,
                    par,
                )
                # S δ = −R with S = [[D + α φ bᵀ, φ eᵀ], [f bᵀ, d]]: w = D⁻¹(−R_q), ρ = bᵀw,
                # s = 1 + ασ. Sherman–Morrison: (D + αφbᵀ)⁻¹φ = z/s, bᵀ(D + αφbᵀ)⁻¹(−R_q) = ρ/s;
                # the border solves its Schur complement (d − f eᵀ σ/s) y = −R_y − f ρ/s, and
                # δ_q = w − z (αρ + eᵀy)/s.
                if it == 1:
                    rho = 0.0
                    for i in range(n):
                        vn = v_pred[i] + gdt * new[i]
                        un = u_pred[i] + bdt2 * new[i]
                        r = mb * (new[i] + tz[i] * vn + w2[i] * un) - phi[i] * load
                        delta[i] = -r * dinv[i]
                        rho += b[i] * delta[i]
                else:
                    # The girder rows are affine in the girder unknowns but for −φP, and the
                    # last update solved their linearisation: their residual is now
                    # R_q = −φ (P − P_lin) up to round-off, so w = z (P − P_lin) and
                    # ρ = σ (P − P_lin). Exact Newton in O(1) (and one O(N) update). This
                    # holds while −φP is the girder rows' only coupling to the block: a
                    # second load on the girder (another set of modes) needs its own term.
                    excess = load - load_lin
                    rho = sigma * excess
                s = 1.0 + alpha * sigma
                force, alpha_l, e_l, f_l, rho_l, s_l = 0.0, 0.0, Z4, Z4, 0.0, 1.0
                if nl > 0:
                    # the lateral rows, as the vertical ones: w_l = D_l⁻¹(−R_l), ρ_l = bᵀw_l,
                    # s_l = 1 + α_l σ_l, folded into the block's Schur complement
                    force, alpha_l, e_l, f_l = _lateral_terms(
                        model, dvb, _padded(u_new, n), _padded(v_new, n), _padded(new, n),
                        gdt, bdt2, par,
                    )  # fmt: skip
                    for i in range(nl):
                        j = o + i
                        r = mb * (new[j] + lat[0, i] * v_new[j] + lat[1, i] * u_new[j])
                        r += mb * lat[2, i] * dv[D_YDD] - phi[i] * force
                        delta[j] = -r * dinvl[i]
                        rho_l += b[i] * delta[j]
                    s_l = 1.0 + alpha_l * sigma_l
                    r_y, d_y = _fold_lateral(r_y, d_y, e_l, f_l, sigma_l / s_l, rho_l / s_l)
                ey, y = _border_solve(nb, s, sigma, rho, r_y, e_y, f_y, d_y)
                for i in range(nb):
                    delta[n + i] = y[i]
                factor = (alpha * rho + ey) / s
                if nl > 0:  # δr = w_l − z_l (α_l ρ_l + e_lᵀy)/s_l
                    factor_l = alpha_l * rho_l
                    for i in range(nb):
                        factor_l += e_l[i] * y[i]
                    factor_l /= s_l
                    for i in range(nl):
                        delta[o + i] -= zl[i] * factor_l
                if it == 1:
                    for i in range(n):
                        delta[i] -= z[i] * factor
                else:
                    for i in range(n):
                        delta[i] = z[i] * (excess - factor)
                # bᵀδ_q, and P + dP·δ with dP·δ = −α bᵀδ_q − eᵀδ_y
                b_delta = rho - sigma * factor
                load_lin = load - alpha * b_delta - ey
                # x * 0 is 0 for a finite x and NaN otherwise: a sum that vectorises (in a
                # loop of its own: the maxima below do not, and would keep it scalar)
                nonfinite = 0.0
                for i in range(dof):
                    new[i] += delta[i]
                    nonfinite += new[i] * 0.0
                # max |δ|, max |ü| on the bit patterns: for doubles >= 0 (the sign bit
                # cleared) they order as the numbers do, and an integer maximum vectorises
                # where a float one (NaN rules) does not; a NaN is caught by the sum above.
                bits_delta, bits_new = 0, 0
                for i in range(dof):
                    bits_delta = max(bits_delta, delta_bits[i] & ABS_BITS)
                    bits_new = max(bits_new, new_bits[i] & ABS_BITS)
                big_bits[0], big_bits[1] = bits_delta, bits_new
                big_delta, big_new = big[0], big[1]
                finite = nonfinite == 0.0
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
            if phase == 1 and events_mode != NO_EVENTS:
                # The block's event functions at the step's end (solve/events.py); the step
                # is not committed when one fires, so the caller can locate it inside.
                direct, first, second = 0.0, 0.0, 0.0
                for i in range(dof):
                    u_new[i] = u_pred[i] + bdt2 * new[i]
                    v_new[i] = v_pred[i] + gdt * new[i]
                for i in range(n):
                    direct += phi[i] * new[i]
                    first += hq[i] * v_new[i]
                    second += hk[i] * u_new[i]
                c_end, which = _events(
                    model,
                    direct + (first + second),
                    dv,
                    _padded(u_new, n),
                    _padded(v_new, n),
                    _padded(new, n),
                    par,
                )
                info[1], info[2] = c_end, which
                if events_mode == STOP_AT_EVENT and c_end > 0.0:
                    counters[0], counters[1], counters[2] = j_out, EVENT, step
                    return
            for i in range(dof):
                acc[i] = new[i]
            if phase == 0:
                if row != initial_row:
                    continue  # a restart records nothing, except the initial state
                rec, tp = 0, t[0]
            else:
                for i in range(dof):
                    u[i] = u_pred[i] + bdt2 * acc[i]
                    vel[i] = v_pred[i] + gdt * acc[i]
                rec, tp = row + 1, t[step + 1]
            # -- outputs at grid point `rec`: running extremes, and the row if it is kept --
            # Ẅ at the accepted acceleration: the last iterate's, moved by the last update's
            # bᵀδ_q (Ẅ is affine in q̈ along the Newmark update)
            w_dd += b_delta
            mid, under, curvature = 0.0, 0.0, 0.0
            for i in range(n):
                mid += u[i] * s_mid[i]
                under += phi[i] * u[i]
                curvature += u[i] * c_mid[i]
            # (and ∫ρA v̈ dx = m_b Σ c_j r̈_j, the girder's lateral vibration in the bridge
            # drive's force below)
            # and the lateral midspan moment's modal part and static series (lat rows 5-7,
            # model.lateral.lateral_midspan_moment)
            lateral_mid, v_dd, vibration = 0.0, 0.0, 0.0
            lateral_moment, point_series, uniform_series = 0.0, 0.0, 0.0
            for i in range(nl):
                lateral_mid += u[o + i] * lat[3, i]
                v_dd += phi[i] * acc[o + i] + (hq[i] * vel[o + i] + hk[i] * u[o + i])
                vibration += lat[2, i] * acc[o + i]
                lateral_moment += u[o + i] * lat[5, i]
                point_series += lat[6, i] * phi[i]
                uniform_series += lat[7, i]
            dvb = _with_lateral(dv, v_dd)
            angle, rate, wheel, rope, drive, depth = _outputs(
                model,
                w_dd,
                dvb,
                _unknowns(u, n, nb),
                _unknowns(vel, n, nb),
                _unknowns(acc, n, nb),
                par,
            )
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
            # the spatial run's: the swing across the girder (the spherical block's second
            # unknown) and the bridge drive's force (model.lateral.bridge_drive_force: the
            # girder at Ÿ and its lateral vibration, the trolley at b = Ÿ + V̈, the rope's pull)
            angle_y, rate_y, lateral_force, bridge_force = 0.0, 0.0, 0.0, 0.0
            lateral = 0.0  # the spatial outputs' sum, for the finiteness test below
            if spatial:
                if model == 4 or model == 5:  # θy is the block's last unknown
                    angle_y, rate_y = u[n + nb - 1], vel[n + nb - 1]
                    # the trolley's horizontal force on the girder, T sinθy − m_c b (b = Ÿ + V̈)
                    lateral_force = rope * np.sin(angle_y) - par[P_MC] * dvb[D_YDD]
                extremes[E_MAX_LATERAL] = max(extremes[E_MAX_LATERAL], abs(lateral_mid))
                if nl > 0:
                    # the static correction of the truncated lateral modes: of H at the
                    # trolley, and of the girder's inertia −ρA Ÿ (ρA = 2 m_b / L)
                    if loaded:
                        lateral_moment += lateral_force * (0.5 * min(xp, span - xp) - point_series)
                    lateral_moment -= (
                        (2 * mb / span) * dv[D_YDD] * (0.125 * span * span - uniform_series)
                    )
                extremes[E_MAX_LATERAL_MOMENT] = max(
                    extremes[E_MAX_LATERAL_MOMENT], abs(lateral_moment)
                )
                if rec == stop_row:
                    extremes[E_STOP_ANGLE_Y] = angle_y
                    extremes[E_STOP_RATE_Y] = rate_y
                yddp = dv[D_YDD]
                extremes[E_MAX_THETA_Y] = max(extremes[E_MAX_THETA_Y], abs(angle_y))
                extremes[E_MAX_BRIDGE_ACC] = max(extremes[E_MAX_BRIDGE_ACC], abs(yddp))
                bridge_force = 2 * mb * yddp + mb * vibration + par[P_MC] * dvb[D_YDD]
                bridge_force -= rope * np.sin(angle_y)
                extremes[E_MAX_BRIDGE_FORCE] = max(extremes[E_MAX_BRIDGE_FORCE], abs(bridge_force))
                lateral = lateral_mid + lateral_force + bridge_force + lateral_moment
            extremes[E_MAX_ACC] = max(extremes[E_MAX_ACC], abs(ap))
            extremes[E_MAX_WHEEL] = max(extremes[E_MAX_WHEEL], wheel)
            extremes[E_MIN_WHEEL] = min(extremes[E_MIN_WHEEL], wheel)
            extremes[E_MAX_ROPE] = max(extremes[E_MAX_ROPE], rope)
            extremes[E_MIN_ROPE] = min(extremes[E_MIN_ROPE], rope)
            extremes[E_MAX_TROLLEY] = max(extremes[E_MAX_TROLLEY], under)
            extremes[E_MAX_MOMENT] = max(extremes[E_MAX_MOMENT], moment)
            # The midspan moment with the static correction of the truncated modes
            # (model.design.corrected_moment): the wheel load times the exact static moment
            # at midspan, min(x, L − x)/2, less its N-mode series Σ c_i φ_i(x).
            corrected = moment
            if loaded:
                series = 0.0
                for i in range(n):
                    series += c_static[i] * phi[i]
                corrected += wheel * (0.5 * min(xp, span - xp) - series)
            extremes[E_MAX_MOMENT_CORRECTED] = max(extremes[E_MAX_MOMENT_CORRECTED], corrected)
            extremes[E_MIN_X] = min(extremes[E_MIN_X], xp)
            extremes[E_MAX_X] = max(extremes[E_MAX_X], xp)
            extremes[E_MAX_DRIVE] = max(extremes[E_MAX_DRIVE], abs(drive))
            # The outputs are checked here, once: a finite acceleration can still give an
            # overflowing load or moment (the sum is not finite if any term is not).
            if not np.isfinite(
                mid + under + angle + rate + wheel + rope + corrected + angle_y + rate_y + lateral
            ):
                # the local index of the step that ends at grid point `rec` (-1: row 0)
                counters[0], counters[1], counters[2] = j_out, NOT_FINITE, rec - first_row - 1
                return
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
                rows_h[j_out, 11] = par[P_L] + dv[D_DL]
                # the load's depth below the girder's line; run() turns it into the height
                rows_h[j_out, 12] = under + depth
                rows_h[j_out, 13] = drive
                if spatial:
                    rows_h[j_out, 14] = dv[D_Y]
                    rows_h[j_out, 15] = dv[D_YD]
                    rows_h[j_out, 16] = dv[D_YDD]
                    rows_h[j_out, 17] = angle_y
                    rows_h[j_out, 18] = rate_y
                    rows_h[j_out, 19] = lateral_mid
                    rows_h[j_out, 20] = lateral_force
                    rows_h[j_out, 21] = bridge_force
                    rows_h[j_out, 22] = lateral_moment
                for i in range(dof):
                    rows_state[j_out, 0, i] = u[i]
                    if keep == 3:
                        rows_state[j_out, 1, i] = vel[i]
                        rows_state[j_out, 2, i] = acc[i]
                j_out += 1
    counters[0], counters[1] = j_out, OK


# -- Python side --------------------------------------------------------------------------------
def _parameters(model):
    """Id, border size, linearity and constant arrays of a crane model (:mod:`cranedyn.model`)."""
    if model.name not in MODEL_IDS:
        raise CranedynError(
            f"simulation.model = {model.name!r} has no compiled kernel yet (kernels exist for "
            f"{', '.join(MODEL_IDS)}); set simulation.integrator = 'reference'"
        )
    girder, block = model.girder, model.block
    if block.size > MAX_BLOCK:
        raise CranedynError(
            f"simulation.model = {model.name!r} has {block.size} unknowns of its own; the "
            f"kernel's border holds at most {MAX_BLOCK}"
        )
    par = np.zeros(N_PAR)
    par[P_MB], par[P_EI] = model.m_b, girder.flexural_rigidity
    par[P_M], par[P_MC], par[P_MP] = block.m, block.m_c, block.m_p
    par[P_L], par[P_G] = block.l, block.g
    for i, name in enumerate(BLOCK_CONSTANTS.get(model.name, ())):
        par[P_X + i] = getattr(block, name)
    k = np.ascontiguousarray(girder.wavenumbers)
    kx = np.multiply.outer(girder.length / 2, k)  # as girder.deflection and girder.moment do
    return (
        MODEL_IDS[model.name],
        block.size,
        bool(block.linear),
        tuple(float(p) for p in par),
        2 * model.zeta * model.omega,
        model.omega**2,
        k,
        np.sin(kx),
        k**2 * np.sin(kx),
        # the N-mode series of the static midspan moment per newton at x: Σ c_i sin(k_i x)
        # (model.design.modal_static_moment)
        2.0 * np.sin(kx) / (girder.length * k**2),
        float(girder.length),
        _lateral_parameters(model),
    )


def _lateral_parameters(model) -> np.ndarray:
    """The lateral modes' constants for ``_run``, shape (8, N_l) (N_l = 0: laterally rigid):
    2ζω, ω², the inertia factor c_j, sin(jπ/2), the wavenumber jπ/L, and for the midspan
    moment (model.lateral.lateral_midspan_moment) EI_z k_j² sin(jπ/2), the point load's static
    series 2 sin(jπ/2)/(L k_j²) and the uniform load's c_j sin(jπ/2)/k_j²."""
    lateral = getattr(model, "lateral", None)
    if lateral is None:
        return np.zeros((8, 0))
    k = lateral.wavenumbers
    mid = np.sin(np.multiply.outer(lateral.length / 2, k))  # as lateral.deflection does
    rows = [2 * model.zeta_z * model.omega_z, model.omega_z**2, model.c_inertia, mid, k]
    rows += [
        lateral.flexural_rigidity * k**2 * mid,
        2.0 * mid / (lateral.length * k**2),
        model.c_inertia * mid / k**2,
    ]
    return np.ascontiguousarray(np.stack(rows))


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
    events : list of (float, str)
        The events located inside steps: time (s) and name (``lift_off``, ``slack``, ...).
    """

    rows: np.ndarray
    time: np.ndarray
    histories: dict[str, np.ndarray]
    u: np.ndarray
    extremes: dict
    newton_iterations: int
    events: list = field(default_factory=list)


def _fail(code: int, time: float, delta: float, settings: NewmarkSettings):
    """Raise the same SimulationError as the reference integrator (and, for outputs that are
    not finite, as the check of a Result's histories)."""
    if code == NOT_FINITE:
        raise not_finite(time, "the outputs of that step")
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


def block_tag(model_id: int) -> tuple[int, ...]:
    """The payload block's id as the compiled loop takes it: a tuple of ``model_id + 1``
    zeros. Its length is part of its type, so each block gets its own compiled loop in which
    the block dispatch is a constant (no branch, no merge of the other blocks' results); an
    int would be one loop for all blocks."""
    return (0,) * (model_id + 1)


def _spatial(model_id: int, bridge: bool) -> bool:
    """Whether a run keeps the spatial histories and extremes (:data:`HISTORY_COLUMNS` after
    :data:`PLANAR_HISTORY_COLUMNS`): it has a bridge, or the spherical block."""
    return bridge or model_id in (
        MODEL_IDS["spherical_pendulum"],
        MODEL_IDS["spherical_elastic_pendulum"],
    )


def _history_columns(spatial: bool) -> tuple[str, ...]:
    """The history columns a run's rows hold (after the time)."""
    return HISTORY_COLUMNS if spatial else PLANAR_HISTORY_COLUMNS


def _summary_and_histories(extremes, stops: bool, spatial: bool, rows_h):
    """A run's summary values (:data:`EXTREME_KEYS`, the spatial ones for a spatial run only)
    from its running ``extremes``, and its histories from its kept rows ``rows_h``; the stop
    state None when the trolley does not stop within the run."""
    summary = dict(zip(EXTREME_KEYS, (float(e) for e in extremes), strict=True))
    if not stops:
        for key in ("max_abs_swing_after_stop_rad", *STOP_STATE, *SPATIAL_EXTREMES[1:3]):
            summary[key] = None
    if not spatial:
        for key in SPATIAL_EXTREMES:
            del summary[key]
    histories = {name: rows_h[:, j + 1] for j, name in enumerate(_history_columns(spatial))}
    depth = histories["load_height"]
    histories["load_height"] = depth[0] - depth  # the rise from t = 0
    return summary, histories


def _new_extremes() -> np.ndarray:
    e = np.full(len(EXTREME_KEYS), -np.inf)
    e[E_T_MAX_MID] = 0.0
    e[E_MIN_WHEEL] = np.inf
    e[E_STOP_ANGLE : E_STOP_WDOT + 1] = np.nan
    e[E_MIN_X] = np.inf
    e[E_MIN_ROPE] = np.inf
    e[E_STOP_ANGLE_Y] = e[E_STOP_RATE_Y] = np.nan
    return e


#: ``_run`` as ``_run_case`` calls it: inlined (see ``_HELPER``; numba cannot inline a call of
#: more than 30 arguments itself), with no Python entry of its own, and not cached on its own:
#: its entries would share ``_run``'s cache file and signatures but not its options, which
#: numba's cache key leaves out. ``_run_case``'s cache entry holds it.
_run_inline = njit(
    **{**_HELPER, "cache": False, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}
)(_run.py_func)


@njit(**_JIT)
def _run_case(
    block, nb, linear, par, tz, w2, k, s_mid, c_mid, c_static, span, lat,
    kind, motion, breakpoints, monotone, edges, counts, drive_span,
    first, stop, chunk, threshold,
    t, ds, de, on_span, restart, iterations,
    last_row, every, stop_row, gamma, beta, tol, max_iter,
    u, vel, acc, extremes, rows_h, rows_state, counters, info,
):  # fmt: skip
    """Steps ``first`` to ``stop`` of one case (``block`` its :func:`block_tag`), chunk by
    chunk of at most ``chunk`` steps, in one call.

    With a motion that has a compiled twin (``kind`` >= 0 and ``motion`` its parameters,
    :func:`cranedyn.solve.sampling.compiled_motion`) each chunk's grid points (from the
    grid's ``edges`` and ``counts``) and drive rows are sampled here into ``t``, ``ds``,
    ``de``, ``on_span`` and ``restart`` just before :func:`_run` integrates them, so the rows
    are still in the cache (only what :func:`_run` reads is written: the trolley's columns,
    and of ``ds`` only the rows of the restarts; the other columns must be zero);
    with ``kind`` = -1 they hold the drive of the one chunk
    ``first .. stop``, sampled by the caller. ``stop_row`` is the grid index of the stop
    (``last_row`` + 1 while not found; the first point at or after ``threshold``).

    Returns ``(newton_iterations, stop_row, lo)``: ``lo`` is the first step of the last
    chunk run (on failure, ``counters[1] != OK``, the chunk that failed: ``t`` still holds its
    points).
    """
    its = 0
    lo = last = first
    while lo < stop:
        last = lo
        size = min(chunk, stop - lo)
        tc = t[: size + 1]
        if kind >= 0:
            _grid_points(edges, counts, lo, tc)
            _fill(kind, motion, breakpoints, drive_span, monotone, lo, tc, ds[:size], de[:size],
                  on_span[:size], restart[:size], False)  # fmt: skip
        if stop_row > last_row and tc[size] >= threshold:
            stop_row = lo + np.searchsorted(tc, threshold)
        iterations[:size] = 0
        _run_inline(
            block, nb, linear, par, tz, w2, k, s_mid, c_mid, c_static, span, lat,
            tc, ds[:size], de[:size], on_span[:size], restart[:size],
            lo, last_row, every, stop_row, gamma, beta, tol, max_iter, NO_EVENTS, 0,
            u, vel, acc, extremes, iterations[:size], rows_h, rows_state, counters, info,
        )  # fmt: skip
        its += iterations[:size].sum()
        if counters[1] != OK:
            break
        lo += size
    return its, stop_row, last


@dataclass
class Job:
    """One case for :func:`run_many`: what :func:`run` takes, by name."""

    model: object
    motion: object
    grid: object
    span: float
    u0: np.ndarray
    v0: np.ndarray
    settings: NewmarkSettings
    output_every: int = 1
    stop_time: float | None = None
    rope: object = None
    release: tuple[float, float] | None = None

    @property
    def stepped(self) -> bool:
        """Whether the case runs through :func:`run` alone, not in a batch: a block with
        events (they are located between compiled calls) or a hoist or release (drive
        columns the batch does not sample)."""
        return bool(self.model.block.EVENTS) or self.rope is not None or self.release is not None


class _Stepper:
    """Calls ``_run`` over a chunk of the grid and handles the block's events in Python.

    ``_run`` stops before committing a step whose end fires an event (``EVENT``); the event
    is then located inside the step (:func:`cranedyn.solve.events.locate`, each trial one
    compiled step from copies of the state), the step is taken to it, the contact state
    switches, and the rest of the step is integrated from a restart, recording the grid
    point at its end as usual. The contact state enters ``_run`` through the drive rows'
    contact columns.
    """

    def __init__(self, model, settings, output, last_row, every, extremes, counters, info):
        self.model = model
        self.consts = _parameters(model)
        self.settings = settings
        self.rows_h, self.rows_state = output
        self.last_row, self.every = last_row, every
        self.extremes, self.counters, self.info = extremes, counters, info
        self.events_mode = STOP_AT_EVENT if model.block.EVENTS else NO_EVENTS
        self.events: list[tuple[float, str]] = []
        self.extra_iterations = 0

    def _call(self, t, ds, de, on, restart, first_row, stop_row, mode, initial_row, state,
              iterations, record=True):  # fmt: skip
        model_id, nb, linear, par, tz, w2, k, s_mid, c_mid, c_static, span, lat = self.consts
        st = self.settings
        u, vel, acc = state
        if record:
            rows_h, rows_state, extremes = self.rows_h, self.rows_state, self.extremes
            every, last_row = self.every, self.last_row
        else:  # a trial or a part step: no grid point, nothing recorded
            rows_h, rows_state = self.rows_h[:0], self.rows_state[:0]
            extremes, every, last_row = _new_extremes(), 1 << 62, -1
            saved = int(self.counters[0])
        _run(
            block_tag(model_id), nb, linear, par, tz, w2, k, s_mid, c_mid, c_static, span, lat,
            t, ds, de, on, restart,
            first_row, last_row, every, stop_row, st.gamma, st.beta, st.tol, st.max_iter,
            mode, initial_row, u, vel, acc, extremes, iterations, rows_h, rows_state,
            self.counters, self.info,
        )  # fmt: skip
        if not record:
            self.counters[0] = saved

    def chunk(self, drive, first_row, stop_row, state, contact, iterations, initial_row=0):
        """Integrate every step of ``drive`` (its first grid point has the global index
        ``first_row``); returns the contact state at its end and fills ``iterations``."""
        n = drive.n_steps
        ds, de = drive.start.copy(), drive.end.copy()
        restart = np.asarray(drive.restart, dtype=bool)
        j = 0
        while j < n:
            ds[j:, D_GROUNDED], ds[j:, D_SLACK] = contact
            de[j:, D_GROUNDED], de[j:, D_SLACK] = contact
            self._call(
                drive.t[j:], ds[j:], de[j:], drive.on_span[j:], restart[j:], first_row + j,
                stop_row, self.events_mode, initial_row if j == 0 else -1, state,
                iterations[j:],
            )  # fmt: skip
            status = int(self.counters[1])
            if status == OK:
                break
            step = j + int(self.counters[2])
            if status != EVENT:
                _fail(status, float(drive.t[step + 1]), float(self.info[0]), self.settings)
            contact = self._events_in_step(drive, ds, de, step, first_row, stop_row, state,
                                           contact, iterations)  # fmt: skip
            j = step + 1
        return contact

    def _trial(self, drive, t0, tau, start_row, contact, on, state):
        """One compiled step of length ``tau`` (s) from ``t0`` on ``state`` (changed in
        place), recording nothing: its end's largest event function, and the index."""
        end = drive.inputs.rows(np.array([t0 + tau]), side=-1)
        end[:, D_GROUNDED], end[:, D_SLACK] = contact
        scratch = np.zeros(1, dtype=np.int64)
        self._call(
            np.array([t0, t0 + tau]), start_row, end, on, np.zeros(1, bool), 0, 1 << 62,
            REPORT_EVENTS, -1, state, scratch, record=False,
        )  # fmt: skip
        if int(self.counters[1]) != OK:
            _fail(int(self.counters[1]), t0 + tau, float(self.info[0]), self.settings)
        self.extra_iterations += int(scratch[0])
        return float(self.info[1]), int(self.info[2])

    def _events_in_step(self, drive, ds, de, step, first_row, stop_row, state, contact, its):
        """The step ``step`` of ``drive`` holds an event: locate it, take the step to it,
        switch, and integrate the rest (which may hold another event)."""
        t0, t1 = float(drive.t[step]), float(drive.t[step + 1])
        on = drive.on_span[step : step + 1]
        start_row = ds[step : step + 1].copy()
        c_end = float(self.info[1])
        while True:
            fixed = (drive, t0, start_row, contact, on)
            tau = locate(
                lambda x, f=fixed: self._trial(f[0], f[1], x, f[2], f[3], f[4],
                                               tuple(a.copy() for a in state))[0],
                t1 - t0, c_end,
            )  # fmt: skip
            _, which = self._trial(drive, t0, tau, start_row, contact, on, state)
            contact = self.model.block.switch(contact, which)
            t0 += tau
            self.events.append((t0, self.model.block.EVENTS[which]))
            # The rest of the step, from a restart with the switched block.
            start_row = drive.inputs.rows(np.array([t0]), side=+1)
            start_row[:, D_GROUNDED], start_row[:, D_SLACK] = contact
            rest_end = de[step : step + 1].copy()
            rest_end[:, D_GROUNDED], rest_end[:, D_SLACK] = contact
            self._call(
                np.array([t0, t1]), start_row, rest_end, on, np.ones(1, bool), first_row + step,
                stop_row, self.events_mode, -1, state, its[step : step + 1],
            )  # fmt: skip
            status = int(self.counters[1])
            if status == OK:
                return contact
            if status != EVENT:
                _fail(status, t1, float(self.info[0]), self.settings)
            c_end = float(self.info[1])
            # The next event is in the rest: its start carries the restarted acceleration,
            # so the trials go on without a restart from the same start row.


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
    rope=None,
    release: tuple[float, float] | None = None,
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
    rope, release
        The hoist's rope length and a release of part of the load, as
        :meth:`~cranedyn.solve.reference.Drive.sample` takes them.

    Raises
    ------
    SimulationError
        As :func:`cranedyn.solve.reference.integrate`, with the same message.
    """
    job = Job(model, motion, grid, span, u0, v0, settings, output_every, stop_time, rope, release)
    if job.stepped:
        return _run_stepped(job, progress, chunk_steps)
    (outcome,) = run_many([job], progress, chunk_steps)
    if isinstance(outcome, BaseException):
        raise outcome
    return outcome


def _run_stepped(job: Job, progress=None, chunk_steps: int = CHUNK_STEPS) -> KernelRun:
    """:func:`run` for a case with events, a hoist or a release: chunk by chunk through
    :class:`_Stepper`, which locates the events between compiled calls."""
    model, motion, grid, span = job.model, job.motion, job.grid, job.span
    u0, v0, settings, output_every, stop_time = (
        job.u0, job.v0, job.settings, job.output_every, job.stop_time
    )  # fmt: skip
    rope, release = job.rope, job.release
    n = grid.n_steps
    every = int(output_every)
    rows = output_rows(n, every)
    duration = grid.duration
    stops = stop_time is not None and stop_time <= duration
    # The same "after the stop" test as Result.summary; the row is found chunk by chunk.
    threshold = stop_threshold(stop_time, duration) if stops else np.inf
    stop_row = n + 1
    spatial = _spatial(MODEL_IDS.get(model.name, -1), hasattr(motion, "evaluate_bridge"))
    rows_h = np.empty((len(rows), 1 + len(_history_columns(spatial))))
    rows_state = np.empty((len(rows), 1, model.n_dof))
    extremes = _new_extremes()
    counters = np.zeros(3, dtype=np.int64)
    info = np.zeros(3)
    stepper = _Stepper(model, settings, (rows_h, rows_state), n, every, extremes, counters, info)
    u, vel, acc = np.array(u0, float), np.array(v0, float), np.zeros(model.n_dof)
    contact = model.block.initial_contact(u[model.N :])
    iterations = np.zeros(min(chunk_steps, n), dtype=np.int64)
    total_iterations = 0
    for lo in range(0, n, chunk_steps):
        hi = min(lo + chunk_steps, n)
        t = grid.points(lo, hi + 1)
        drive = Drive.sample(motion, t, span, rope=rope, release=release)
        # Drive.sample marks its first step as a restart; only a real breakpoint is one.
        drive.restart[0] = lo == 0 or bool(np.isin(t[0], drive.inputs.breakpoints))
        if stop_row > n and t[-1] >= threshold:
            stop_row = lo + int(np.searchsorted(t, threshold, side="left"))
        iterations[:] = 0
        contact = stepper.chunk(drive, lo, stop_row, (u, vel, acc), contact, iterations)
        total_iterations += int(iterations[: hi - lo].sum())
        if progress is not None:
            progress(hi, n)
    summary, histories = _summary_and_histories(extremes, stops, spatial, rows_h)
    return KernelRun(
        rows=rows,
        time=rows_h[:, 0],
        histories=histories,
        u=rows_state[:, 0, :],
        extremes=summary,
        newton_iterations=total_iterations + stepper.extra_iterations,
        events=stepper.events,
    )


def run_many(
    jobs: list[Job],
    progress=None,
    chunk_steps: int = CHUNK_STEPS,
    sample_in_kernel: bool = True,
) -> list[KernelRun | SimulationError]:
    """:func:`run` for several cases with the same number of modes and the same payload
    model: one set of arrays for all, and each case's drive sampled chunk by chunk
    (:mod:`cranedyn.solve.sampling`) and run by :func:`_run_case`, case after case.

    Returns, in order, each case's :class:`KernelRun`, or the :class:`SimulationError` it
    failed with (the other cases go on). ``progress(done, total)`` counts the steps of all.
    ``sample_in_kernel`` False samples every chunk in a call of its own before the compiled
    call integrates it (the same numbers; benchmarks/bench_sweep.py times the kernel alone
    that way).
    """
    if not jobs:
        return []
    if any(job.stepped for job in jobs):
        # The cases with events, a hoist or a release run one by one; the rest together.
        out: list = [None] * len(jobs)
        rest = [c for c, job in enumerate(jobs) if not job.stepped]
        for c, job in enumerate(jobs):
            if job.stepped:
                try:
                    out[c] = _run_stepped(job, None, chunk_steps)
                except SimulationError as exc:
                    out[c] = exc
        for c, outcome in zip(rest, run_many([jobs[c] for c in rest], None, chunk_steps),
                              strict=True):  # fmt: skip
            out[c] = outcome
        if progress is not None:
            total = sum(job.grid.n_steps for job in jobs)
            progress(total, total)
        return out
    count = len(jobs)
    params = [_parameters(job.model) for job in jobs]
    bridges = {hasattr(job.motion, "evaluate_bridge") for job in jobs}  # motion.CraneMotion
    if len({(p[0], p[6].size, p[11].shape) for p in params}) > 1 or len(bridges) > 1:
        raise ValueError(
            "run_many needs cases of one payload model and one number of modes, with a bridge "
            "in all or in none"
        )
    bridge = bridges.pop()
    spatial = _spatial(params[0][0], bridge)
    n_steps = np.array([job.grid.n_steps for job in jobs], dtype=np.int64)
    every = np.array([int(job.output_every) for job in jobs], dtype=np.int64)
    rows = [output_rows(int(n), int(e)) for n, e in zip(n_steps, every, strict=True)]
    row_at = np.concatenate([[0], np.cumsum([len(r) for r in rows])]).astype(np.int64)
    # The same "after the stop" test as Result.summary; the row is found chunk by chunk.
    stops = [job.stop_time is not None and job.stop_time <= job.grid.duration for job in jobs]
    threshold = [
        stop_threshold(job.stop_time, job.grid.duration) if stop else np.inf
        for job, stop in zip(jobs, stops, strict=True)
    ]
    stop_row = n_steps + 1
    dof = jobs[0].model.n_dof
    rows_h = np.empty((int(row_at[-1]), 1 + len(_history_columns(spatial))))
    rows_state = np.empty((int(row_at[-1]), 1, dof))
    extremes = np.stack([_new_extremes() for _ in jobs])
    counters = np.zeros((count, 3), dtype=np.int64)
    info = np.zeros((count, 1))
    u = np.array([np.asarray(job.u0, float) for job in jobs])
    vel = np.array([np.asarray(job.v0, float) for job in jobs])
    acc = np.zeros((count, dof))
    columns = [np.array([p[i] for p in params]) for i in range(12)]
    model_id, nb, linear, pars, tz, w2, k, s_mid, c_mid, c_static, span, lat = columns
    settings = [job.settings for job in jobs]
    gamma = np.array([s.gamma for s in settings])
    beta = np.array([s.beta for s in settings])
    tol = np.array([s.tol for s in settings])
    max_iter = np.array([s.max_iter for s in settings], dtype=np.int64)
    block = block_tag(int(model_id[0]))
    iterations_total = np.zeros(count, dtype=np.int64)
    failed: list[SimulationError | None] = [None] * count
    total, done = int(n_steps.sum()), 0
    # One set of chunk arrays for every case, reused chunk after chunk (fresh arrays of this
    # size are new pages, page-faulted in at every chunk). A case's chunk is sampled
    # (solve.sampling) just before the kernel integrates it, so its drive rows (nine columns
    # at both ends of every step, about 1.2 MB per chunk) are still in the cache when the
    # kernel reads them: sampling every case of a 32-case batch first and then running them
    # cost three times as much sampling time. A motion with a compiled twin is sampled inside
    # the compiled call, which runs all the case's chunks; any other motion one chunk at a
    # time, sampled here (and with ``progress``, every case goes chunk by chunk).
    longest = int(min(chunk_steps, n_steps.max()))
    t = np.empty(longest + 1)
    # a run without a bridge: rows without its columns (model.drive.PLANAR_WIDTH)
    # (zeros: the twins write only the trolley's columns, the other inputs stay zero)
    ds = np.zeros((longest, len(DRIVE_COLUMNS) if bridge else PLANAR_WIDTH))
    de = np.zeros_like(ds)
    on_span = np.empty(longest, dtype=bool)
    restart = np.empty_like(on_span)
    iterations = np.empty(longest, dtype=np.int64)
    no_twin = (-1, (0.0,) * 7)
    twins = [compiled_motion(job.motion) if sample_in_kernel else None for job in jobs]
    dirty = [False]  # whether a chunk sampled here may have left other columns non-zero

    def call(c: int, first: int, stop: int) -> None:
        """Steps ``first .. stop`` of case ``c`` (its drive sampled here without a twin)."""
        job, twin = jobs[c], twins[c]
        kind, motion = twin or no_twin
        if twin is None:
            size = stop - first
            sample_into(job.motion, job.grid, job.span, first, t[: size + 1], ds[:size],
                        de[:size], on_span[:size], restart[:size])  # fmt: skip
            dirty[0] = True
        elif dirty[0]:
            ds[:, D_A + 1 :] = de[:, D_A + 1 :] = 0.0
            dirty[0] = False
        r0, r1 = row_at[c], row_at[c + 1]
        its, stop_row[c], lo = _run_case(
            block, nb[c], linear[c], params[c][3], tz[c], w2[c], k[c], s_mid[c], c_mid[c],
            c_static[c], span[c], lat[c],
            kind, motion, breakpoints[c], monotone[c], job.grid.edges, job.grid.counts,
            float(job.span), first, stop, chunk_steps, threshold[c],
            t, ds, de, on_span, restart, iterations,
            n_steps[c], every[c], stop_row[c], gamma[c], beta[c], tol[c], max_iter[c],
            u[c], vel[c], acc[c], extremes[c], rows_h[r0:r1], rows_state[r0:r1],
            counters[c], info[c],
        )  # fmt: skip
        iterations_total[c] += its
        if counters[c, 1] != OK:
            step = int(counters[c, 2])
            try:
                _fail(int(counters[c, 1]), float(t[step + 1]), float(info[c, 0]), settings[c])
            except SimulationError as exc:
                failed[c] = exc

    breakpoints = [
        np.ascontiguousarray(job.motion.breakpoints if twin else (), dtype=float)
        for job, twin in zip(jobs, twins, strict=True)
    ]
    monotone = [bool(getattr(job.motion, "monotone", False)) for job in jobs]
    if progress is None and all(twins):
        for c in range(count):
            call(c, 0, int(n_steps[c]))
    else:
        for lo in range(0, int(n_steps.max()), chunk_steps):
            for c in range(count):
                if failed[c] is None and lo < n_steps[c]:
                    call(c, lo, min(lo + chunk_steps, int(n_steps[c])))
                    done += min(chunk_steps, int(n_steps[c]) - lo)
            if progress is not None:
                progress(done, total)
    out: list[KernelRun | SimulationError] = []
    for c in range(count):
        if failed[c] is not None:
            out.append(failed[c])
            continue
        mine_h = rows_h[row_at[c] : row_at[c + 1]]
        summary, histories = _summary_and_histories(extremes[c], stops[c], spatial, mine_h)
        out.append(
            KernelRun(
                rows=rows[c],
                time=mine_h[:, 0],
                histories=histories,
                u=rows_state[row_at[c] : row_at[c + 1], 0, :],
                extremes=summary,
                newton_iterations=int(iterations_total[c]),
            )
        )
    return out


def _offsets(sizes: list[int]) -> np.ndarray:
    """Start of each of consecutive blocks of ``sizes``, and the end: shape (len + 1,)."""
    return np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)


def integrate(
    model, drive: Drive, u0: np.ndarray, v0: np.ndarray, settings: NewmarkSettings
) -> Trajectory:
    """Drop-in replacement of :func:`cranedyn.solve.reference.integrate` on a pre-sampled drive.

    Returns every step, like the reference; :func:`run` is the memory-lean path.
    """
    n, dof = drive.n_steps, model.n_dof
    spatial = _spatial(MODEL_IDS.get(model.name, -1), drive.start.shape[1] > PLANAR_WIDTH)
    rows_h = np.empty((n + 1, 1 + len(_history_columns(spatial))))
    rows_state = np.empty((n + 1, 3, dof))
    counters = np.zeros(3, dtype=np.int64)
    info = np.zeros(3)
    iterations = np.zeros(n, dtype=np.int64)
    stepper = _Stepper(model, settings, (rows_h, rows_state), n, 1, _new_extremes(), counters,
                       info)  # fmt: skip
    u, vel, acc = np.array(u0, float), np.array(v0, float), np.zeros(dof)
    contact = model.block.initial_contact(u[model.N :])
    stepper.chunk(drive, 0, n + 1, (u, vel, acc), contact, iterations)
    # The contact state of each grid point: the initial one, switched at every event.
    contact_all = np.empty((n + 1, 2))
    contact_all[:] = contact
    for time, name in stepper.events:
        after = int(np.searchsorted(drive.t, time, side="right"))
        contact = model.block.switch(contact, model.block.EVENTS.index(name))
        contact_all[after:] = contact
    return Trajectory(
        rows_state[:, 0], rows_state[:, 1], rows_state[:, 2], iterations, contact_all,
        stepper.events,
    )  # fmt: skip


# The cache of the functions above follows every module and constant compiled into them (the
# sampling, the drive's columns), not this file alone.
follow_dependencies(__name__)
