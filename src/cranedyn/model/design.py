"""Design quantities of a run: dynamic amplification, bending stress, deflection limit.

All closed forms are for a simply supported Euler–Bernoulli girder of span L and rigidity EI
(Roark's Formulas for Stress and Strain, table 8.1, cases 1e and 2e):

- point load P at ``a`` (``b = L − a``): moment ``P a b / L`` under the load, midspan
  deflection ``P a' (3L² − 4a'²) / (48 EI)`` with ``a' = min(a, b)``;
- self-weight ``w = ρ A g`` per metre: midspan deflection ``5 w L⁴ / (384 EI)``, midspan
  moment ``w L² / 8``.

The modal bending moment ``EI Σ (iπ/L)² sin(iπx/L) q_i`` converges only like 1/N under a
point load (the exact moment has a kink under the load); at midspan with the load near
midspan its relative truncation error is about ``4 / (π² N)``, i.e. 4 % with 10 modes and
1 % only from 41 modes. The *static correction* (mode-acceleration method) adds the part of
the static moment that the N modes miss, ``P(t) [M_exact(x; x_c) − M_N(x; x_c)]`` with the
wheel load P(t): the truncated modes are stiff and answer quasi-statically. The corrected
moment is what the stress uses.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .girder import ModalGirder


def static_moment(span: float, load, a, x) -> np.ndarray:
    """Exact static bending moment (N m, sagging positive) at ``x`` (m) under a point load
    ``load`` (N) at ``a`` (m); zero when the load is off the span. Arrays broadcast."""
    load, a, x = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (load, a, x)))
    on = (a >= 0) & (a <= span)
    moment = np.where(a <= x, load * a * (span - x) / span, load * x * (span - a) / span)
    return np.where(on, moment, 0.0)


def static_midspan_deflection(span: float, rigidity: float, load, a) -> np.ndarray:
    """Exact static midspan deflection (m, downward) under a point load ``load`` (N) at ``a``
    (m) on a span (m) of rigidity EI (N m²); zero off the span."""
    a = np.asarray(a, dtype=float)
    near = np.minimum(a, span - a)
    delta = np.asarray(load) * near * (3 * span**2 - 4 * near**2) / (48 * rigidity)
    return np.where((a >= 0) & (a <= span), delta, 0.0)


def modal_static_moment(girder: ModalGirder, load, a, x) -> np.ndarray:
    """The N-mode approximation of :func:`static_moment` (what the modal series gives)."""
    # x stays unbroadcast: at a fixed section its recurrence below is scalar arithmetic.
    load, a = np.broadcast_arrays(np.asarray(load, dtype=float), np.asarray(a, dtype=float))
    x = np.asarray(x, dtype=float)
    k = girder.wavenumbers
    # q_i = P φ_i(a) / (m_b ω_i²) and M = EI Σ k_i² sin(k_i x) q_i; m_b ω_i² = EI L k_i⁴ / 2,
    # so M = P Σ 2 sin(k_i a) sin(k_i x) / (L k_i²). sin(k_i a) comes from the recurrence
    # sin((i+1)θ) = 2 cos θ sin(iθ) − sin((i−1)θ): N cheap passes instead of N·n sines.
    theta_a, theta_x = np.pi * a / girder.length, np.pi * x / girder.length
    two_ca, two_cx = 2 * np.cos(theta_a), 2 * np.cos(theta_x)
    on = (a >= 0) & (a <= girder.length)
    if x.ndim == 0:
        # A fixed section (the summary's midspan): the series is Σ c_i sin(iθ_a) with constant
        # c_i, which Clenshaw's recurrence sums in three array operations per mode.
        coefficients = 2.0 * np.sin(k * float(x)) / (girder.length * k**2)
        b1, b2 = np.zeros_like(a), np.zeros_like(a)
        for c in coefficients[::-1]:
            b1, b2 = two_ca * b1 - b2 + c, b1
        return np.where(on, load * b1 * np.sin(theta_a), 0.0)
    sa_prev, sa = np.zeros_like(a), np.sin(theta_a)
    sx_prev, sx = np.zeros_like(x), np.sin(theta_x)
    total = np.zeros(np.broadcast_shapes(a.shape, x.shape))
    for i in range(girder.modes):
        total += (2.0 / (girder.length * k[i] ** 2) * sx) * sa
        sa_prev, sa = sa, two_ca * sa - sa_prev
        sx_prev, sx = sx, two_cx * sx - sx_prev
    return np.where(on, load * total, 0.0)


def corrected_moment(
    girder: ModalGirder, q: np.ndarray, x, wheel_load, trolley_position
) -> np.ndarray:
    """Bending moment (N m) at ``x`` with the static correction of the truncated modes.

    Parameters
    ----------
    girder : ModalGirder
    q : ndarray, shape (n, N)
        Modal coordinates (m).
    x : float or ndarray, shape (n,)
        Where the moment is wanted (m); may follow the trolley.
    wheel_load : ndarray, shape (n,)
        Load of the trolley on the girder (N).
    trolley_position : ndarray, shape (n,)
        x_c (m).

    Returns
    -------
    ndarray, shape (n,)
    """
    q = np.asarray(q, dtype=float)
    k = girder.wavenumbers
    if np.ndim(x) == 0:  # a fixed section: one curvature vector for every row
        modal = girder.flexural_rigidity * (q @ (k**2 * np.sin(k * float(x))))
    else:
        curvature = k**2 * np.sin(np.multiply.outer(np.asarray(x, dtype=float), k))
        modal = girder.flexural_rigidity * np.sum(curvature * q, axis=-1)
    x = np.broadcast_to(np.asarray(x, dtype=float), q.shape[:-1])
    missing = static_moment(girder.length, wheel_load, trolley_position, x) - modal_static_moment(
        girder, wheel_load, trolley_position, x
    )
    return modal + missing


def sine_table(girder: ModalGirder, a) -> np.ndarray:
    """``sin(k_i a)`` for every mode, shape (N, n): the mode shapes at positions ``a`` (m),
    zero off the span. Built by the recurrence sin((i+1)θ) = 2 cos θ sin(iθ) − sin((i−1)θ),
    one contiguous row per mode."""
    a = np.asarray(a, dtype=float)
    theta = np.pi * a / girder.length
    table = np.empty((girder.modes, a.size))
    two_c = 2 * np.cos(theta)
    table[0] = np.sin(theta)
    if girder.modes > 1:
        table[1] = two_c * table[0]
    for i in range(2, girder.modes):
        np.multiply(two_c, table[i - 1], out=table[i])
        table[i] -= table[i - 2]
    table[:, (a < 0) | (a > girder.length)] = 0.0
    return table


#: rows of a block in :func:`section_moments`: its N x rows work arrays stay in cache
_BLOCK_ROWS = 4096


def section_moments(
    girder: ModalGirder, q: np.ndarray, sections, wheel_load, trolley_position
) -> np.ndarray:
    """:func:`corrected_moment` at several fixed sections at once, shape (n, S) in N m.

    ``M(x) = Σ_i sin(k_i x) [EI k_i² q_i − P 2 sin(k_i a) / (L k_i²)] + P M_exact(x; a)``:
    the modal moment plus the static part the N modes miss, regrouped so that every section
    costs one column of a matrix product. Rows go in blocks small enough to stay in cache.

    Parameters
    ----------
    q : ndarray, shape (n, N)
        Modal coordinates (m).
    sections : sequence of float, length S
        Positions x (m) on the span.
    wheel_load, trolley_position : ndarray, shape (n,)
        P (N) and x_c (m).
    """
    x = np.asarray(sections, dtype=float)
    k, L = girder.wavenumbers, girder.length
    a = np.asarray(trolley_position, dtype=float)
    load = np.where((a >= 0) & (a <= L), np.asarray(wheel_load, dtype=float), 0.0)
    q = np.asarray(q, dtype=float)
    shapes = np.sin(np.multiply.outer(k, x))  # (N, S)
    stiffness = (girder.flexural_rigidity * k**2)[:, None]
    flexibility = (2.0 / (L * k**2))[:, None]
    moment = np.empty((a.size, x.size))
    for start in range(0, a.size, _BLOCK_ROWS):
        rows = slice(start, start + _BLOCK_ROWS)
        # (N, rows): mode by mode, each row contiguous
        weights = stiffness * q[rows].T
        static = sine_table(girder, a[rows])
        static *= load[rows]
        static *= flexibility
        weights -= static
        moment[rows] = weights.T @ shapes
    # The exact static moment P a (L − x) / L left of the section, P x (L − a) / L right of it.
    load_a = load * a / L
    for j, xj in enumerate(x):
        moment[:, j] += np.where(a <= xj, load_a * (L - xj), xj * (load - load_a))
    return moment


def self_weight_at(scenario, x) -> tuple[np.ndarray, np.ndarray]:
    """Deflection (m) and moment (N m) of the girder under its own weight at ``x`` (m).

    ``w x (L³ − 2 L x² + x³) / (24 EI)`` and ``w x (L − x) / 2`` with ``w = ρ A g``
    (Roark, table 8.1, case 2e).
    """
    gd = scenario.girder
    x = np.asarray(x, dtype=float)
    w = gd.density * gd.area * scenario.simulation.gravity
    ei = gd.youngs_modulus * gd.second_moment
    L = gd.length
    return w * x * (L**3 - 2 * L * x**2 + x**3) / (24 * ei), w * x * (L - x) / 2


def section_histories(result) -> dict[str, np.ndarray]:
    """Moment, stress and deflection at the scenario's sections, each shape (n, S).

    ``section_moment`` (N m) has the static correction of the truncated modes;
    ``section_deflection`` (m) is the modal sum; both add the girder's self weight when
    ``girder.include_self_weight`` is set. ``section_stress`` (Pa) is the moment over each
    section's modulus W, and is absent without ``girder.section_modulus``.
    """
    sc = result.scenario
    girder = ModalGirder.from_scenario(sc)
    h = result.histories
    sections = np.asarray(sc.sections, dtype=float)
    moment = section_moments(
        girder, result.modal_coordinates, sections, h["wheel_load"], h["trolley_position"]
    )
    deflection = girder.deflection(result.modal_coordinates, sections)
    if sc.girder.include_self_weight:
        sw_deflection, sw_moment = self_weight_at(sc, sections)
        moment += sw_moment
        deflection = deflection + sw_deflection
    out = {"section_moment": moment, "section_deflection": deflection}
    moduli = sc.section_moduli()
    if moduli is not None:
        out["section_stress"] = moment / np.asarray(moduli)
    return out


def self_weight_midspan(scenario) -> tuple[float, float]:
    """Midspan deflection (m) and moment (N m) of the girder under its own weight."""
    gd = scenario.girder
    w = gd.density * gd.area * scenario.simulation.gravity
    ei = gd.youngs_modulus * gd.second_moment
    return 5 * w * gd.length**4 / (384 * ei), w * gd.length**2 / 8


def design_histories(result) -> dict[str, np.ndarray]:
    """Extra time histories of a Result, shape (n,) each.

    ``quasi_static_midspan_deflection`` (m): the closed-form static midspan deflection under
    ``(m_c + m_p) g`` at the trolley position; ``midspan_moment_corrected`` (N m): the midspan
    moment with the static correction (live load only, no self-weight).
    """
    sc = result.scenario
    girder = ModalGirder.from_scenario(sc)
    h = result.histories
    x_c = h["trolley_position"]
    weight = (sc.trolley.mass + sc.payload.mass) * sc.simulation.gravity
    return {
        "quasi_static_midspan_deflection": static_midspan_deflection(
            girder.length, girder.flexural_rigidity, weight, x_c
        ),
        "midspan_moment_corrected": corrected_moment(
            girder, result.modal_coordinates, girder.length / 2, h["wheel_load"], x_c
        ),
    }


def design_summary(result, summary: dict[str, Any]) -> dict[str, Any]:
    """The design keys of the summary (see the README's summary table).

    ``summary`` is the run's summary so far; its ``max_midspan_deflection_m`` (taken over every
    step) is the dynamic maximum the amplification factor divides.
    """
    sc = result.scenario
    gd = sc.girder
    girder = ModalGirder.from_scenario(sc)
    h = result.histories
    # The integrators take the trolley's range and the corrected moment over every step
    # (they are in ``summary`` then); a Result without them has its kept rows.
    low = summary.get("min_trolley_position_m")
    high = summary.get("max_trolley_position_m")
    if low is None or high is None:
        low, high = float(h["trolley_position"].min()), float(h["trolley_position"].max())
    # The static midspan deflection grows as the load nears midspan, so its maximum over the
    # move is at midspan itself when the path (continuous) crosses it, else at the end of
    # the range closest to it.
    nearest = min(max(gd.length / 2, low), high)
    weight = (sc.trolley.mass + sc.payload.mass) * sc.simulation.gravity
    quasi = float(static_midspan_deflection(gd.length, girder.flexural_rigidity, weight, nearest))
    dynamic = float(summary["max_midspan_deflection_m"])
    moment = summary.get("max_midspan_moment_corrected_Nm")
    if moment is None:
        moment = float(
            corrected_moment(
                girder,
                result.modal_coordinates,
                gd.length / 2,
                h["wheel_load"],
                h["trolley_position"],
            ).max()
        )
    sw_deflection, sw_moment = self_weight_midspan(sc) if gd.include_self_weight else (0.0, 0.0)
    # The largest live-load deflection: at midspan or under the trolley, both taken over every
    # step. The span's maximum lies between the two and, when the load is near midspan where
    # deflections peak, coincides with them.
    total_deflection = max(dynamic, float(summary["max_trolley_deflection_m"])) + sw_deflection
    total_moment = moment + sw_moment
    modulus = midspan_modulus(sc)
    ratio = gd.length / total_deflection if total_deflection > 0 else None
    limit = gd.deflection_limit_ratio
    return {
        "min_trolley_position_m": low,
        "max_trolley_position_m": high,
        "quasi_static_midspan_deflection_m": quasi,
        "dynamic_amplification_factor": dynamic / quasi if quasi > 0 else None,
        "max_midspan_moment_corrected_Nm": moment,
        "self_weight_midspan_deflection_m": sw_deflection if gd.include_self_weight else None,
        "self_weight_midspan_moment_Nm": sw_moment if gd.include_self_weight else None,
        "max_design_deflection_m": total_deflection,
        "max_design_midspan_moment_Nm": total_moment,
        "max_midspan_bending_stress_Pa": (total_moment / modulus if modulus is not None else None),
        "deflection_ratio": ratio,
        "deflection_limit_ratio": limit,
        "deflection_limit_exceeded": (
            None if limit is None else bool(ratio is not None and ratio < limit)
        ),
    }


def midspan_modulus(scenario) -> float | None:
    """W (m^3) at midspan: the single ``girder.section_modulus``, or the entry of a list for a
    section at midspan (None if no listed section is there, or without a modulus)."""
    moduli = scenario.section_moduli()
    if moduli is None:
        return None
    if not isinstance(scenario.girder.section_modulus, tuple):
        return moduli[0]
    for x, w in zip(scenario.sections, moduli, strict=True):
        if abs(x - scenario.girder.length / 2) <= 1e-9 * scenario.girder.length:
            return w
    return None
