"""A straightforward dense compiled Newmark-Newton integrator of the pendulum model.

For comparison only: the same equations, predictors, Newton test and breakpoint restarts as
:mod:`cranedyn.solve.reference`, compiled with numba, but each Newton iteration builds the full
(N + 1) x (N + 1) tangent of the pendulum model (``cranedyn.model.crane.Pendulum.jacobians``)
and solves it with LAPACK (``np.linalg.solve``, O(N³)), as one would write it without
exploiting the structure.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _pendulum(acc, u, vel, phi, dphi, ddphi, v, a, mb, m, mp, l, g, tz, w2, gdt, bdt2, r, tan):
    n = phi.size
    th, thd, thdd = u[n], vel[n], acc[n]
    s, c = np.sin(th), np.cos(th)
    dh_dqd = 2 * v * dphi
    dh_dq = a * dphi + v * v * ddphi
    w_dd = phi @ acc[:n] + dh_dqd @ vel[:n] + dh_dq @ u[:n]
    load = m * (g - w_dd) + mp * l * (thdd * s + thd**2 * c)
    for i in range(n):
        r[i] = mb * (acc[i] + tz[i] * vel[i] + w2[i] * u[i]) - phi[i] * load
    r[n] = mp * l * (l * thdd + a * c + (g - w_dd) * s)
    # tangent = M + γΔt C + βΔt² K, assembled entry by entry
    for i in range(n):
        for j in range(n):
            tan[i, j] = m * phi[i] * (phi[j] + gdt * dh_dqd[j] + bdt2 * dh_dq[j])
        tan[i, i] += mb + gdt * mb * tz[i] + bdt2 * mb * w2[i]
        tan[i, n] = -phi[i] * mp * l * (s + gdt * 2 * thd * c + bdt2 * (thdd * c - thd**2 * s))
        tan[n, i] = -mp * l * s * (phi[i] + gdt * dh_dqd[i] + bdt2 * dh_dq[i])
    tan[n, n] = mp * l**2 + bdt2 * mp * l * (-a * s + (g - w_dd) * c)


@njit(cache=True)
def integrate_dense(
    k, mb, m, mp, l, g, tz, w2, t, x, v, a_start, a_end, on_span, restart, u0, v0, gamma, beta,
    tol, max_iter,
):  # fmt: skip
    """Pendulum model over the drive's grid; returns u at every grid point, shape (n+1, N+1)."""
    n = k.size
    dof = n + 1
    steps = t.size - 1
    out = np.empty((steps + 1, dof))
    u = u0.copy()
    vel = v0.copy()
    acc = np.zeros(dof)
    out[0] = u
    r = np.empty(dof)
    tan = np.empty((dof, dof))
    for step in range(steps):
        if restart[step]:
            if on_span[step]:
                phi, dphi, ddphi = (
                    np.sin(k * x[step]),
                    k * np.cos(k * x[step]),
                    -(k**2) * np.sin(k * x[step]),
                )
            else:
                phi, dphi, ddphi = np.zeros(n), np.zeros(n), np.zeros(n)
            _pendulum(np.zeros(dof), u, vel, phi, dphi, ddphi, v[step], a_start[step], mb, m, mp, l,
                      g, tz, w2, 0.0, 0.0, r, tan)  # fmt: skip
            acc = np.linalg.solve(tan, -r)
        dt = t[step + 1] - t[step]
        u_pred = u + dt * vel + (0.5 - beta) * dt**2 * acc
        v_pred = vel + (1 - gamma) * dt * acc
        xe = x[step + 1]
        if on_span[step]:
            phi, dphi, ddphi = np.sin(k * xe), k * np.cos(k * xe), -(k**2) * np.sin(k * xe)
        else:
            phi, dphi, ddphi = np.zeros(n), np.zeros(n), np.zeros(n)
        new = acc.copy()
        for _ in range(max_iter):
            u_new = u_pred + beta * dt**2 * new
            v_new = v_pred + gamma * dt * new
            _pendulum(new, u_new, v_new, phi, dphi, ddphi, v[step + 1], a_end[step], mb, m, mp, l,
                      g, tz, w2, gamma * dt, beta * dt**2, r, tan)  # fmt: skip
            delta = np.linalg.solve(tan, -r)
            new = new + delta
            if np.max(np.abs(delta)) <= tol * (1 + np.max(np.abs(new))):
                break
        acc = new
        u = u_pred + beta * dt**2 * acc
        vel = v_pred + gamma * dt * acc
        out[step + 1] = u
    return out


def run_dense(model, drive, u0, v0, settings):
    """Run :func:`integrate_dense` on a prepared pendulum problem (see ``runner.prepare``)."""
    if model.name != "pendulum":
        raise ValueError("the dense comparison integrator implements the pendulum model only")
    return integrate_dense(
        np.ascontiguousarray(model.girder.wavenumbers),
        model.m_b,
        model.m,
        model.m_p,
        model.l,
        model.g,
        2 * model.zeta * model.omega,
        model.omega**2,
        drive.t,
        drive.x,
        drive.v,
        drive.a_start,
        drive.a_end,
        drive.on_span,
        np.asarray(drive.restart, dtype=bool),
        np.asarray(u0, float),
        np.asarray(v0, float),
        settings.gamma,
        settings.beta,
        settings.tol,
        settings.max_iter,
    )
