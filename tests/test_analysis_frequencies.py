"""Girder frequencies, pendulum frequency, resonance cable length and the run warning."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import cranedyn
from cranedyn.analysis import (
    frequency_table,
    loaded_frequencies,
    resonance_band,
    resonance_warning,
)
from cranedyn.cli import main
from cranedyn.model.girder import ModalGirder

EXAMPLES = Path(cranedyn.__file__).parent / "examples"


def exact_central_mass_fundamental(length, ei, rho_a, mass):
    """Fundamental ω (rad/s) of a simply supported Euler–Bernoulli beam with a point mass at
    midspan, from the exact frequency equation of the symmetric modes.

    On the half span, w = A sin βx + B sinh βx (w = w'' = 0 at the support); symmetry gives
    w'(L/2) = 0 and the mass the shear jump -2 EI w'''(L/2) = M ω² w(L/2). With a = L/2:
    4 cos βa = (M β / ρA)(sin βa − cos βa tanh βa), ω = β² √(EI/ρA). Its limits are checked
    below: M → 0 gives βL = π, a massless beam gives ω² = 48 EI / (M L³).
    """
    a = length / 2

    def f(beta):
        return 4 * math.cos(beta * a) - mass * beta / rho_a * (
            math.sin(beta * a) - math.cos(beta * a) * math.tanh(beta * a)
        )

    beta = brentq(f, 1e-9 / a, (math.pi / 2) / a, xtol=1e-15, rtol=1e-15)
    return beta**2 * math.sqrt(ei / rho_a)


def test_exact_equation_has_the_known_limits():
    # Unloaded: ω_1 = (π/L)² √(EI/ρA); massless beam: the spring 48 EI / L³ with the mass M.
    L, ei, rho_a = 31.0, 2.06e11 * 0.3238, 7850 * 0.24
    assert exact_central_mass_fundamental(L, ei, rho_a, 1e-9) == pytest.approx(
        (math.pi / L) ** 2 * math.sqrt(ei / rho_a), rel=1e-9
    )
    heavy = 1e4 * rho_a * L
    assert exact_central_mass_fundamental(L, ei, rho_a, heavy) == pytest.approx(
        math.sqrt(48 * ei / (heavy * L**3)), rel=1e-4
    )


def test_unloaded_frequencies_match_closed_form(qd300):
    # ω_i = (iπ/L)² √(EI/ρA): the closed form for a simply supported Euler–Bernoulli beam.
    table = frequency_table(qd300)
    g = qd300.girder
    i = np.arange(1, qd300.simulation.modes + 1)
    expected = (i * np.pi / g.length) ** 2 * np.sqrt(
        g.youngs_modulus * g.second_moment / (g.density * g.area)
    )
    np.testing.assert_allclose(table.unloaded, expected, rtol=1e-12)
    # With no mass on it the generalised eigenproblem gives them back.
    girder = ModalGirder.from_scenario(qd300)
    np.testing.assert_allclose(loaded_frequencies(girder, 10.0, 0.0), expected, rtol=1e-10)


def test_loaded_fundamental_converges_to_the_exact_central_mass_value(qd300):
    g = qd300.girder
    ei, rho_a = g.youngs_modulus * g.second_moment, g.density * g.area
    mass = qd300.trolley.mass + qd300.payload.mass
    exact = exact_central_mass_fundamental(g.length, ei, rho_a, mass)
    values = []
    for n in (1, 3, 9, 27):
        girder = ModalGirder(g.length, ei, rho_a, n)
        values.append(loaded_frequencies(girder, g.length / 2, mass)[0])
    values = np.array(values)
    # Rayleigh–Ritz: upper bounds that fall toward the exact value as modes are added.
    assert np.all(values >= exact * (1 - 1e-12))
    assert np.all(np.diff(values) <= 0)
    assert values[-1] == pytest.approx(exact, rel=2e-4)
    # The one-mode model with a central point mass: ω² = m_b ω_1² / (m_b + M).
    m_b = rho_a * g.length / 2
    omega1 = (math.pi / g.length) ** 2 * math.sqrt(ei / rho_a)
    assert values[0] == pytest.approx(omega1 * math.sqrt(m_b / (m_b + mass)), rel=1e-12)


def test_loaded_fundamental_off_centre_against_rayleigh_quotient(qd300):
    # Rayleigh's quotient with the static deflection shape of a point load at a (Roark case
    # 2e): an independent upper bound, within a fraction of a percent of the true value.
    g = qd300.girder
    ei, rho_a, L = g.youngs_modulus * g.second_moment, g.density * g.area, g.length
    mass = qd300.trolley.mass + qd300.payload.mass
    a = 0.3 * L
    b = L - a
    x = np.linspace(0.0, L, 20001)
    shape = np.where(
        x <= a, b * x * (L**2 - b**2 - x**2), a * (L - x) * (L**2 - a**2 - (L - x) ** 2)
    ) / (6 * L * ei)
    w_a = b * a * (L**2 - b**2 - a**2) / (6 * L * ei)
    curvature = np.gradient(np.gradient(shape, x), x)
    strain = np.trapezoid(ei * curvature**2, x)
    kinetic = np.trapezoid(rho_a * shape**2, x) + mass * w_a**2
    rayleigh = math.sqrt(strain / kinetic)
    girder = ModalGirder(L, ei, rho_a, 40)
    computed = loaded_frequencies(girder, a, mass)[0]
    assert computed <= rayleigh * (1 + 1e-4)
    assert computed == pytest.approx(rayleigh, rel=5e-3)


def test_elastic_rope_adds_the_two_dof_bouncing_mode(qd300):
    # One girder mode with the trolley mass, and a payload on a spring: the 2-DOF system
    # K = [[K1 + k φ², -k φ], [-k φ, k]], M = diag(m_b + m_c φ², m_p); its characteristic
    # polynomial gives ω² in closed form.
    g = qd300.girder
    girder = ModalGirder(g.length, g.youngs_modulus * g.second_moment, g.density * g.area, 1)
    m_c, m_p, k, x = qd300.trolley.mass, qd300.payload.mass, 2.0e8, 12.0
    phi = math.sin(math.pi * x / g.length)
    k11, k12, k22 = girder.modal_mass * girder.omega[0] ** 2 + k * phi**2, -k * phi, k
    m11, m22 = girder.modal_mass + m_c * phi**2, m_p
    # det(K - λ M) = m11 m22 λ² - (k11 m22 + k22 m11) λ + (k11 k22 - k12²)
    lam = np.roots([m11 * m22, -(k11 * m22 + k22 * m11), k11 * k22 - k12**2])
    np.testing.assert_allclose(
        loaded_frequencies(girder, x, m_c, k, m_p), np.sqrt(np.sort(lam)), rtol=1e-10
    )


def test_resonance_band_along_the_move(qd300):
    table = frequency_table(qd300)
    # The band along the move spans the loaded fundamental from the start (2 m) to midspan.
    band = resonance_band(qd300)
    assert band.high == pytest.approx(table.resonance_length_loaded, rel=1e-12)
    assert band.low < band.high
    # With an elastic rope the criterion uses the coupled crane's lowest vertical mode.
    elastic = qd300.replace({"simulation.model": "elastic_pendulum", "payload.rope_EA": 2e9})
    table_e = frequency_table(elastic)
    assert table_e.loaded[0] < table.loaded[0]  # the rope's spring softens the support
    assert resonance_band(elastic).high == pytest.approx(table_e.resonance_length_loaded, rel=1e-12)


def test_shipped_examples_do_not_warn():
    # duty_*.toml are duty files (cranedyn fatigue), not scenarios; their base is checked here
    for path in sorted(p for p in EXAMPLES.glob("*.toml") if not p.name.startswith("duty_")):
        scenario = cranedyn.load_scenario(path)
        assert resonance_warning(scenario) is None, path.name


def test_run_warns_once_on_stderr_near_resonance(short_qd300, tmp_path, capsys):
    band = resonance_band(short_qd300)
    near = short_qd300.replace(
        {"payload.cable_length": band.high * 1.05, "simulation.integrator": "reference"}
    )
    path = tmp_path / "near.toml"
    path.write_text(near.to_toml())
    main(["run", str(path), "--json"])  # returns normally: the exit code stays 0
    captured = capsys.readouterr()
    # the run's own warnings (e.g. dt_too_coarse_modes for this coarse run) follow it
    lines = [x for x in captured.err.strip().splitlines() if "resonance" in x]
    assert len(lines) == 1 and lines[0].startswith("warning: cable length")
    json.loads(captured.out)
    # A zero margin switches the warning off; far from resonance there is none.
    assert resonance_warning(near.replace({"simulation.resonance_margin": 0.0})) is None
    assert resonance_warning(near.replace({"simulation.resonance_margin": 0.01})) is None
    assert resonance_warning(short_qd300) is None
    assert resonance_warning(near.replace({"simulation.model": "mass"})) is None  # no swing


def test_modes_command_prints_table_and_plot(qd300, tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(qd300.to_toml())
    main(["modes", str(path), "--json", "--plot", str(tmp_path / "f.png")])
    data = json.loads(capsys.readouterr().out)
    assert len(data["modes"]) == qd300.simulation.modes
    assert (tmp_path / "f.png").stat().st_size > 1000
    assert data["resonance_cable_length_loaded_m"] == pytest.approx(
        4 * qd300.simulation.gravity / data["modes"][0]["loaded_rad_s"] ** 2
    )
    main(["modes", str(path)])
    text = capsys.readouterr().out
    assert "pendulum frequency" in text and "resonance cable length" in text
    with pytest.raises(SystemExit) as exc:
        main(["modes", str(path), "--position", "40"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--position" in err[0]
