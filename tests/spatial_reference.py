"""Independent reference for spatial moves: the crane's Lagrange equations in three dimensions,
derived here with sympy and integrated with ``scipy.integrate.solve_ivp``.

Nothing here calls cranedyn. The equations are written from the energies, following the
public convention of docs/model.md (x along the girder, y along the runway, z up):

- girder: vertical modes ``w(x, t) = Σ sin(iπx/L) q_i`` (positive downward) and, in the bridge's
  moving frame, lateral modes ``v(x, t) = Σ sin(jπx/L) r_j`` (positive toward +y);
- trolley at ``r_c = (x_c, Y + V, −W)`` with ``W = w(x_c)``, ``V = v(x_c)``; ``x_c(t)`` (trolley
  travel), ``Y(t)`` (bridge travel) and the rope length ``l(t)`` are prescribed;
- payload at ``r_p = r_c + l (sin θx cos θy, sin θy, −cos θx cos θy)`` on a rigid rope, or
  (``elastic=True``) at ``r_c + (l + s)(…)`` on an elastic rope of stretch s, stiffness
  ``k = EA / l(t)`` (``Crane.EA`` is the reeving's n EA) and damping c, always taut: the rope
  adds ``½ k s²`` to V and the generalised force ``−c ṡ`` on s.

    T = ½ρA ∫ [ẇ² + (Ẏ + v̇)²] dx + ½ m_c |ṙ_c|² + ½ m_p |ṙ_p|²
    V = ½ EI ∫ w''² dx + ½ EI_z ∫ v''² dx + m_c g z_c + m_p g z_p

with modal damping ``−2 ζ ω m_b`` on each girder mode as a generalised force. The beam integrals
are done by sympy. The outputs are recovered from Newton's law on the payload and the trolley:

- rope tension ``T_r = m_p (r̈_p + g ẑ) · (r_c − r_p) / |r_c − r_p|``;
- wheel load (vertical force of the trolley on the girder, down positive)
  ``P = m_c (g − Ẅ) + T_r cos θx cos θy``;
- lateral wheel force (horizontal force of the trolley on the girder, +y)
  ``H = T_r sin θy − m_c (Ÿ + V̈)``;
- drive force (the trolley drive's force along x) ``F = m_c ẍ_c − T_r sin θx cos θy``;
- bridge drive force (the bridge drive's force along y): the rate of change of the y-momentum
  of everything the bridge carries, ``d/dt [ρA ∫ (Ẏ + v̇) dx + m_c ẏ_c + m_p ẏ_p]``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

#: (value, first, second derivative) of a prescribed coordinate at time t
Drive = Callable[[float], tuple[float, float, float]]


@dataclass(frozen=True)
class Crane:
    """A crane for the reference, SI units; ``I_z`` is the lateral second moment (m⁴)."""

    L: float
    E: float
    rho: float
    A: float
    I: float  # noqa: E741  (the notation of docs/model.md)
    I_z: float
    m_c: float
    m_p: float
    g: float = 9.81
    zeta: float = 0.0
    zeta_z: float = 0.0
    EA: float = 0.0  # N, n EA of an elastic rope (k = EA / l)
    c_rope: float = 0.0  # N s/m, the elastic rope's damping


_t = sp.Symbol("t", real=True)
_x = sp.Symbol("x", real=True)


@functools.cache
def _equations(n_vertical: int, n_lateral: int, elastic: bool = False):
    """Mass matrix, right-hand side and output expressions, lambdified.

    The unknowns are ``u = [q_1..q_Nv, r_1..r_Nl, θx, θy]`` (and the stretch s after them on
    an elastic rope); the prescribed inputs are ``(x_c, ẋ_c, ẍ_c, Y, Ẏ, Ÿ, l, l̇, l̈)``.
    """
    L, E, rho, A, I, Iz, mc, mp, g, zeta, zeta_z, EA, c_rope = sp.symbols(
        "L E rho A I I_z m_c m_p g zeta zeta_z EA c_rope", positive=True
    )
    q = [sp.Function(f"q{i}")(_t) for i in range(1, n_vertical + 1)]
    r = [sp.Function(f"r{j}")(_t) for j in range(1, n_lateral + 1)]
    thx, thy = sp.Function("thx")(_t), sp.Function("thy")(_t)
    xc, Y, ell = sp.Function("xc")(_t), sp.Function("Y")(_t), sp.Function("ell")(_t)
    stretch = sp.Function("s")(_t) if elastic else sp.S.Zero
    coords = [*q, *r, thx, thy, *([stretch] if elastic else [])]

    w = sum((sp.sin(i * sp.pi * _x / L) * q[i - 1] for i in range(1, n_vertical + 1)), sp.S.Zero)
    v = sum((sp.sin(j * sp.pi * _x / L) * r[j - 1] for j in range(1, n_lateral + 1)), sp.S.Zero)
    beam_T = rho * A / 2 * sp.integrate(sp.diff(w, _t) ** 2, (_x, 0, L))
    beam_T += rho * A / 2 * sp.integrate((sp.diff(Y, _t) + sp.diff(v, _t)) ** 2, (_x, 0, L))
    beam_V = E * I / 2 * sp.integrate(sp.diff(w, _x, 2) ** 2, (_x, 0, L))
    beam_V += E * Iz / 2 * sp.integrate(sp.diff(v, _x, 2) ** 2, (_x, 0, L))

    W, V = w.subs(_x, xc), v.subs(_x, xc)
    r_c = sp.Matrix([xc, Y + V, -W])
    unit = sp.Matrix([sp.sin(thx) * sp.cos(thy), sp.sin(thy), -sp.cos(thx) * sp.cos(thy)])
    r_p = r_c + (ell + stretch) * unit
    vel_c, vel_p = r_c.diff(_t), r_p.diff(_t)
    T = beam_T + mc / 2 * vel_c.dot(vel_c) + mp / 2 * vel_p.dot(vel_p)
    Vp = beam_V + mc * g * r_c[2] + mp * g * r_p[2] + EA / ell * stretch**2 / 2
    lag = T - Vp

    m_b = rho * A * L / 2

    def modal_damping(ratio, stiffness, coord, i):
        omega = (i * sp.pi / L) ** 2 * sp.sqrt(stiffness / (rho * A))
        return -2 * ratio * omega * m_b * sp.diff(coord, _t)

    damping = [modal_damping(zeta, E * I, q[i - 1], i) for i in range(1, n_vertical + 1)]
    damping += [modal_damping(zeta_z, E * Iz, r[j - 1], j) for j in range(1, n_lateral + 1)]
    damping += [0, 0] + ([-c_rope * sp.diff(stretch, _t)] if elastic else [])
    eoms = [
        sp.diff(sp.diff(lag, sp.diff(c, _t)), _t) - sp.diff(lag, c) - Q
        for c, Q in zip(coords, damping, strict=True)
    ]

    n = len(coords)
    u = sp.symbols(f"u0:{n}")
    ud = sp.symbols(f"ud0:{n}")
    udd = sp.symbols(f"udd0:{n}")
    drive = sp.symbols("xc xcd xcdd Y Yd Ydd l ld ldd")
    subs = []
    for c, a, b, s in zip(coords, udd, ud, u, strict=True):
        subs += [(sp.diff(c, _t, 2), a), (sp.diff(c, _t), b), (c, s)]
    for f, (s0, s1, s2) in zip((xc, Y, ell), (drive[0:3], drive[3:6], drive[6:9]), strict=True):
        subs += [(sp.diff(f, _t, 2), s2), (sp.diff(f, _t), s1), (f, s0)]

    def plain(expr):
        for old, new in subs:  # second derivatives first, then first, then the functions
            expr = expr.subs(old, new)
        return expr

    eoms = [sp.expand(plain(e)) for e in eoms]
    mass = sp.Matrix([[sp.diff(e, a) for a in udd] for e in eoms])
    rest = sp.Matrix([e.subs({a: 0 for a in udd}) for e in eoms])

    acc_p = plain(r_p.diff(_t, 2))
    acc_c = plain(r_c.diff(_t, 2))
    pos_c, pos_p = plain(r_c), plain(r_p)
    length = drive[6] + (u[-1] if elastic else 0)
    tension = mp * (acc_p + sp.Matrix([0, 0, g])).dot(pos_c - pos_p) / length
    momentum_y = rho * A * sp.integrate(sp.diff(Y, _t) + sp.diff(v, _t), (_x, 0, L))
    momentum_y += mc * vel_c[1] + mp * vel_p[1]
    bridge_force = plain(sp.diff(momentum_y, _t))
    tx, ty = u[n_vertical + n_lateral], u[n_vertical + n_lateral + 1]
    cx_cy = sp.cos(tx) * sp.cos(ty)
    outputs = sp.Matrix(
        [
            mc * (g + acc_c[2]) + tension * cx_cy,  # wheel load P; z̈_c = −Ẅ
            tension * sp.sin(ty) - mc * acc_c[1],  # lateral wheel force H
            mc * drive[2] - tension * sp.sin(tx) * sp.cos(ty),  # drive force F
            tension,
            bridge_force,  # the bridge drive's force along y
        ]
    )
    params = (L, E, rho, A, I, Iz, mc, mp, g, zeta, zeta_z, EA, c_rope)
    args = (params, u, ud, drive)
    return (
        sp.lambdify(args, mass, "numpy", cse=True),
        sp.lambdify(args, rest, "numpy", cse=True),
        sp.lambdify((*args, udd), outputs, "numpy", cse=True),
    )


@dataclass(frozen=True)
class Solution:
    """Reference histories at the requested times, each of shape (n,) unless stated."""

    t: np.ndarray
    q: np.ndarray  # (n, Nv) vertical modal coordinates (m)
    r: np.ndarray  # (n, Nl) lateral modal coordinates (m)
    theta_x: np.ndarray
    theta_y: np.ndarray
    q_rate: np.ndarray  # (n, Nv) m/s
    r_rate: np.ndarray  # (n, Nl) m/s
    theta_x_rate: np.ndarray  # rad/s
    theta_y_rate: np.ndarray  # rad/s
    stretch: np.ndarray  # m, the elastic rope's stretch s (zero on a rigid rope)
    stretch_rate: np.ndarray  # m/s
    midspan_deflection: np.ndarray  # m, down positive
    lateral_midspan_deflection: np.ndarray  # m, +y
    trolley_deflection: np.ndarray  # m, down positive, under the trolley
    wheel_load: np.ndarray  # N
    lateral_wheel_force: np.ndarray  # N, on the girder, +y
    drive_force: np.ndarray  # N
    rope_tension: np.ndarray  # N
    bridge_drive_force: np.ndarray  # N, along +y


def solve(
    crane: Crane,
    n_vertical: int,
    n_lateral: int,
    trolley: Drive,
    bridge: Drive,
    rope: Drive,
    t_eval: np.ndarray,
    breakpoints=(),
    q0=None,
    r0=None,
    theta0=(0.0, 0.0),
    rate0=(0.0, 0.0),
    rtol: float = 1e-10,
    atol: float = 1e-12,
    elastic: bool = False,
    stretch0: float = 0.0,
) -> Solution:
    """Integrate the reference with DOP853, restarting at every breakpoint of the drives
    (where an acceleration jumps), and return every output at ``t_eval`` (s). ``elastic``:
    the payload hangs on the elastic rope, with the stretch ``stretch0`` (m) at the start."""
    mass_fn, rest_fn, out_fn = _equations(n_vertical, n_lateral, elastic)
    c = crane
    params = (c.L, c.E, c.rho, c.A, c.I, c.I_z, c.m_c, c.m_p, c.g, c.zeta, c.zeta_z, c.EA,
              c.c_rope)  # fmt: skip
    na = n_vertical + n_lateral  # the first angle's index
    n = na + 2 + int(elastic)

    def drives(t):
        return (*trolley(t), *bridge(t), *rope(t))

    def accelerations(t, y):
        u, ud = y[:n], y[n:]
        d = drives(t)
        m = np.asarray(mass_fn(params, u, ud, d), dtype=float)
        f = -np.asarray(rest_fn(params, u, ud, d), dtype=float).ravel()
        return np.linalg.solve(m, f)

    def rhs(t, y):
        return np.concatenate([y[n:], accelerations(t, y)])

    y = np.zeros(2 * n)
    if q0 is not None:
        y[:n_vertical] = q0
    if r0 is not None:
        y[n_vertical : n_vertical + n_lateral] = r0
    y[na : na + 2], y[n + na : n + na + 2] = theta0, rate0
    if elastic:
        y[na + 2] = stretch0

    t_eval = np.asarray(t_eval, dtype=float)
    edges = np.unique(np.concatenate([[t_eval[0], t_eval[-1]], np.asarray(breakpoints, float)]))
    edges = edges[(edges >= t_eval[0]) & (edges <= t_eval[-1])]
    states = np.empty((len(t_eval), 2 * n))
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        inside = (t_eval >= lo) & (t_eval <= hi)
        sol = solve_ivp(
            rhs, (lo, hi), y, method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval[inside]
        )
        if not sol.success:
            raise RuntimeError(sol.message)
        states[inside] = sol.y.T
        y = solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=rtol, atol=atol).y[:, -1]

    outputs = np.empty((len(t_eval), 5))
    trolley_w = np.empty(len(t_eval))
    for k, (t, s) in enumerate(zip(t_eval, states, strict=True)):
        acc = accelerations(t, s)
        outputs[k] = np.asarray(out_fn(params, s[:n], s[n:], drives(t), acc), float).ravel()
        x = trolley(t)[0]
        trolley_w[k] = sum(np.sin(i * np.pi * x / c.L) * s[i - 1] for i in range(1, n_vertical + 1))
    q, r = states[:, :n_vertical], states[:, n_vertical : n_vertical + n_lateral]
    mid_v = np.sin(np.arange(1, n_vertical + 1) * np.pi / 2)
    mid_l = np.sin(np.arange(1, n_lateral + 1) * np.pi / 2)
    return Solution(
        t=t_eval,
        q=q,
        r=r,
        theta_x=states[:, na],
        theta_y=states[:, na + 1],
        q_rate=states[:, n : n + n_vertical],
        r_rate=states[:, n + n_vertical : n + na],
        theta_x_rate=states[:, n + na],
        theta_y_rate=states[:, n + na + 1],
        stretch=states[:, na + 2] if elastic else np.zeros(len(t_eval)),
        stretch_rate=states[:, n + na + 2] if elastic else np.zeros(len(t_eval)),
        midspan_deflection=q @ mid_v,
        lateral_midspan_deflection=r @ mid_l,
        trolley_deflection=trolley_w,
        wheel_load=outputs[:, 0],
        lateral_wheel_force=outputs[:, 1],
        drive_force=outputs[:, 2],
        rope_tension=outputs[:, 3],
        bridge_drive_force=outputs[:, 4],
    )


def constant(value: float) -> Drive:
    """A coordinate that stands still at ``value``."""
    return lambda t: (value, 0.0, 0.0)


def trapezoid(start: float, speed: float, accel_time: float, distance: float) -> Drive:
    """Constant acceleration for ``accel_time``, cruise, constant deceleration, rest: the
    ``constant`` profile of docs/model.md, written again here. ``distance`` may be negative."""
    sign = np.sign(distance)
    a0 = speed / accel_time
    cruise = abs(distance) / speed - accel_time
    t1, t2 = accel_time, accel_time + cruise
    t3 = t2 + accel_time

    def drive(t):
        if t <= 0:
            return start, 0.0, 0.0
        if t <= t1:
            return start + sign * a0 * t**2 / 2, sign * a0 * t, sign * a0
        x1 = a0 * t1**2 / 2
        if t <= t2:
            return start + sign * (x1 + speed * (t - t1)), sign * speed, 0.0
        if t <= t3:
            s = t - t2
            x = x1 + speed * cruise + speed * s - a0 * s**2 / 2
            return start + sign * x, sign * (speed - a0 * s), -sign * a0
        return start + distance, 0.0, 0.0

    drive.breakpoints = (0.0, t1, t2, t3)
    return drive


def delayed(drive: Drive, delay: float) -> Drive:
    """``drive`` started ``delay`` (s) later, standing at its start until then; its
    breakpoints shift with it."""

    def later(t):
        return drive(t - delay)

    later.breakpoints = tuple(np.add(drive.breakpoints, delay))
    return later


def breakpoints(*drives: Drive) -> np.ndarray:
    """The sorted breakpoints (s) of all the drives that have them, once each."""
    found = [np.asarray(d.breakpoints, float) for d in drives if hasattr(d, "breakpoints")]
    return np.unique(np.concatenate(found)) if found else np.zeros(0)


def away_from(t, points, gap: float = 1e-3) -> np.ndarray:
    """Mask of the times ``t`` (s) more than ``gap`` (s) from every one of ``points``: where
    a history that jumps with an acceleration at the drives' breakpoints is compared."""
    return np.min(np.abs(np.subtract.outer(np.asarray(t, float), points)), axis=1) > gap
