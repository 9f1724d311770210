"""`cranedyn reproduce`: the paper's studies, their table, figures and HTML report.

The table's numbers are checked against answers computed here independently of the code that
produced them: the paper's peak accelerations (section 4.2.2) from v_max, l and g; the
resonance cable length from the closed-form girder frequency; the swing of a pendulum on a
rigid support from scipy's ODE solver; the moving-force deflection from Frýba's published
dynamic amplification factors.
"""

from __future__ import annotations

import csv
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import cranedyn
from cranedyn.cli import main
from cranedyn.motion import trolley_motion
from cranedyn.paper import report, studies


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory) -> Path:
    """One quick reproduce run shared by the tests of this module."""
    out = tmp_path_factory.mktemp("reproduce")
    report.reproduce(out, quick=True)
    return out


def _table(out: Path) -> list[dict[str, str]]:
    with (out / "table.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _value(rows, study, quantity, case) -> float:
    (row,) = [r for r in rows if (r["study"], r["quantity"], r["case"]) == (study, quantity, case)]
    return float(row["value"])


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.headings, self.tables = [], [], 0, 0
        self._in_h2 = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs["src"])
            assert attrs.get("alt"), "every figure has alt text"
        if tag == "a":
            self.links.append(attrs["href"])
        if tag == "h2":
            self.headings += 1
        if tag == "table":
            self.tables += 1


def test_every_file_is_written_and_non_empty(quick_report):
    for stem in report.FIGURES:
        path = quick_report / f"{stem}.png"
        assert path.stat().st_size > 10_000, path  # a real figure, not an empty canvas
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for name in ("table.csv", "table.md", "summaries.json", "index.html"):
        assert (quick_report / name).stat().st_size > 0, name
    scenarios = sorted((quick_report / "scenarios").glob("*.toml"))
    assert len(scenarios) == len(studies.plan(quick=True))
    # every saved scenario reads back: a user can rerun any single case
    cranedyn.load_scenario(scenarios[0])
    assert not list(quick_report.rglob(".*.tmp")), "no temporary files left behind"


def test_html_report_references_existing_files(quick_report):
    page = (quick_report / "index.html").read_text(encoding="utf-8")
    parser = _Links()
    parser.feed(page)
    parser.close()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert sorted(parser.images) == sorted(f"{stem}.png" for stem in report.FIGURES)
    for ref in parser.images + parser.links:
        target = quick_report / ref
        if ref.endswith("/"):  # a folder: the scenario files
            assert target.is_dir() and any(target.glob("*.toml")), ref
            continue
        assert target.is_file() and target.stat().st_size > 0, ref
    assert "scenarios/" in parser.links
    assert parser.tables == 1
    assert parser.headings == len(studies.STUDIES) + 1  # a section per study + the table
    assert "ASSUMED" in page and "Quick mode" in page


def test_every_study_figure_has_units_a_title_and_a_legend():
    # Deflections in mm, angles in rad, every axis with data labelled with its unit.
    unit = re.compile(r"\((mm|m|s|rad|rad/s|m/s|m/s²|mm, downward \+)\)")
    res = studies.run_studies(studies.plan(quick=True), quick=True)
    stems = []
    for stem, fig in report.study_figures(res):
        stems.append(stem)
        assert fig.get_suptitle() or any(ax.get_title() for ax in fig.axes), stem
        if "difference" in stem:
            # small multiples: each panel's title names its cable; no legend over the data
            assert not fig.legends and not any(ax.get_legend() for ax in fig.axes), stem
            assert all(ax.get_title().startswith("l = ") for ax in fig.axes if ax.lines), stem
        else:
            assert fig.legends or any(ax.get_legend() for ax in fig.axes), stem
        for ax in (ax for ax in fig.axes if ax.lines):
            assert unit.search(ax.get_ylabel()), (stem, ax.get_ylabel())
            assert ax.get_xlabel() == "" or unit.search(ax.get_xlabel()), (stem, ax.get_xlabel())
        deflection_axes = [ax for ax in fig.axes if "deflection" in ax.get_ylabel()]
        assert all("(mm" in ax.get_ylabel() for ax in deflection_axes), stem
    assert sorted(stems) == sorted(report.FIGURES)


def test_markdown_table_matches_csv(quick_report):
    rows = _table(quick_report)
    lines = (quick_report / "table.md").read_text().splitlines()
    assert len(lines) == len(rows) + 2
    assert lines[1] == "|" + "---|" * len(report.TABLE_COLUMNS)
    body = [line for i, line in enumerate(lines) if i != 1]
    assert all(line.count(" | ") >= len(report.TABLE_COLUMNS) - 1 for line in body)


def test_peak_accelerations_match_the_paper(quick_report):
    # Section 4.2.2: t_a = swing period 2 pi sqrt(l/g) with l = 20 m, g = 9.8 m/s^2 and
    # v_max = 0.4167 m/s; peaks a0 = v/t_a (constant), (pi/2) a0 (sine), 2 a0 (ramp).
    a0 = 0.4167 / (2 * math.pi * math.sqrt(20.0 / 9.8))
    expected = {"constant": a0, "sine": math.pi / 2 * a0, "ramp": 2 * a0}
    paper = {"constant": 0.0464, "sine": 0.0729, "ramp": 0.0928}  # the paper, section 4.2.2
    rows = _table(quick_report)
    for profile in expected:
        value = _value(rows, "4.2.2", "peak trolley acceleration", profile)
        assert value == pytest.approx(expected[profile], rel=1e-5)  # the CSV keeps 6 digits
        assert abs(value - paper[profile]) < 5e-5  # the paper prints 3 significant digits


def test_resonance_length_formula(quick_report):
    # The QD-300t/31m set of docs/model.md: L = 31 m, E = 2.06e11 Pa, I = 0.3238 m^4,
    # rho = 7850 kg/m^3, A = 0.24 m^2, g = 9.8 m/s^2.
    omega_1 = (math.pi / 31.0) ** 2 * math.sqrt(2.06e11 * 0.3238 / (7850.0 * 0.24))
    length = 4 * 9.8 / omega_1**2  # the paper's statement: sqrt(g / l) = omega_1 / 2
    rows = _table(quick_report)
    table_omega = _value(
        rows, "4.2.3", "girder fundamental frequency omega_1 (unloaded)", "(pi/L)^2 sqrt(EI/rho A)"
    )
    table_length = _value(
        rows, "4.2.3", "resonance cable length 4g/omega_1^2 (unloaded)", "sqrt(g/l) = omega_1/2"
    )
    assert table_omega == pytest.approx(omega_1, rel=1e-5)  # the CSV keeps 6 digits
    assert table_length == pytest.approx(length, rel=1e-5)
    assert table_length < 6.0  # far below the shortest cable studied, as the paper says
    # One sine mode with the trolley (80 t) and payload (300 t) at midspan: the modal mass
    # rho A L / 2 against 380 t, omega^2 = omega_1^2 m_b / (m_b + M).
    m_b = 7850.0 * 0.24 * 31.0 / 2
    loaded = omega_1 * math.sqrt(m_b / (m_b + 380e3))
    table_loaded = _value(
        rows,
        "4.2.3",
        "girder fundamental frequency, load at midspan (one mode)",
        "omega_1 sqrt(m_b / (m_b + m_c + m_p))",
    )
    table_loaded_length = _value(
        rows, "4.2.3", "resonance cable length, load at midspan (one mode)", "sqrt(g/l) = omega/2"
    )
    assert table_loaded == pytest.approx(loaded, rel=1e-5)
    assert table_loaded_length == pytest.approx(4 * 9.8 / loaded**2, rel=1e-5)


def test_swing_numbers_against_closed_forms(quick_report):
    rows = _table(quick_report)
    # Constant acceleration a0 for one whole swing period from rest, rigid support, small
    # angles: theta swings between 0 and -2 a0/g and returns to rest, so the deceleration
    # (the mirror image) does the same; the residual swing is (2a/g)|sin(w tau/2)| = 0.
    a0 = 0.4167 / (2 * math.pi * math.sqrt(20.0 / 9.8))
    max_swing = _value(rows, "4.2.2", "max |swing angle|", "constant")
    assert max_swing == pytest.approx(2 * a0 / 9.8, rel=2e-3)
    assert _value(rows, "4.2.2", "residual swing amplitude", "constant") < 1e-3 * max_swing
    # sine and ramp: the residual swing of the linear rigid-support equation solved by scipy
    for profile in ("sine", "ramp"):
        amplitude = _linear_swing_after_stop(profile, 20.0, 9.8)
        simulated = _value(rows, "4.2.2", "residual swing amplitude", profile)
        theory = _value(
            rows, "4.2.2", "residual swing amplitude, linear rigid-support theory", profile
        )
        assert theory == pytest.approx(amplitude, rel=1e-5)  # the CSV keeps 6 digits
        # the flexible girder, the finite angle and the coarse quick time step
        assert simulated == pytest.approx(amplitude, rel=5e-3)
    # and the paper's observation: the smoother curves leave more residual swing
    assert _value(rows, "4.2.2", "residual swing amplitude", "ramp") > _value(
        rows, "4.2.2", "residual swing amplitude", "sine"
    )


def _linear_swing_after_stop(profile: str, length: float, gravity: float) -> float:
    """Amplitude of l th'' + g th = -a(t) from rest, after the move, by solve_ivp.

    The acceleration curves are written out here from docs/model.md (the paper's equations
    (14)-(16)): the move of qd300t31m_swing_period.toml, 27 m at 0.4167 m/s with t_a equal to
    the swing period of a 20 m cable.
    """
    v, t_a = 0.4167, 2 * math.pi * math.sqrt(20.0 / 9.8)
    a0, t_c = v / t_a, 27.0 / v - t_a

    def pulse(tau: float) -> float:  # the acceleration phase, 0 <= tau <= t_a
        if profile == "sine":
            return math.pi / 2 * a0 * math.sin(math.pi * tau / t_a)
        return 4 * a0 * (tau / t_a if tau < t_a / 2 else 1 - tau / t_a)  # ramp

    def rhs(t, y, sign, start):
        return [y[1], -(gravity * y[0] + sign * pulse(t - start)) / length]

    w = math.sqrt(gravity / length)
    y = np.zeros(2)
    pieces = [
        (0.0, t_a / 2, 1),
        (t_a / 2, t_a, 1),
        (t_a + t_c, t_a + t_c + t_a / 2, -1),
        (t_a + t_c + t_a / 2, 2 * t_a + t_c, -1),
    ]
    previous_end = 0.0
    for lo, hi, sign in pieces:
        if lo > previous_end:  # cruise: free swing, a = 0
            y = solve_ivp(
                lambda t, y: [y[1], -gravity * y[0] / length],
                (previous_end, lo),
                y,
                rtol=1e-10,
                atol=1e-13,
            ).y[:, -1]
        start = 0.0 if sign > 0 else t_a + t_c
        y = solve_ivp(rhs, (lo, hi), y, args=(sign, start), rtol=1e-10, atol=1e-13).y[:, -1]
        previous_end = hi
    return math.hypot(y[0], y[1] / w)


def test_swing_validation_difference_is_the_known_period_errors(quick_report):
    # Section 4.1.2 (Fig. 4): the simulated swing drifts in phase from the small-angle,
    # rigid-support closed form by two known period errors: the trapezoidal Newmark rule
    # lengthens the period by (w dt)^2 / 12 (Hughes, The Finite Element Method, 1987, sec.
    # 9.3), and the nonlinear pendulum by A^2 / 16 at amplitude A (the first term of the
    # elliptic-integral series). After a phase w t the difference is at most
    # A w t ((w dt)^2 / 12 + A^2 / 16); the flexible girder adds next to nothing.
    scenario = studies.plan(quick=True)["4.1.2/swing"]
    length, g = scenario.payload.cable_length, scenario.simulation.gravity
    dt, t_end = scenario.simulation.dt, trolley_motion(scenario).stop_time  # 15 + 30 + 15 s
    rows = _table(quick_report)
    amplitude = _value(rows, "4.1.2", "max |swing angle|", "simulated")
    difference = _value(rows, "4.1.2", "max |simulated - rigid-support closed form|", "swing angle")
    w = math.sqrt(g / length)
    bound = amplitude * w * t_end * ((w * dt) ** 2 / 12 + amplitude**2 / 16)
    # The amplitude is smaller than its maximum for most of the run: measured 0.85 of the
    # bound at the quick dt = 50 ms, 0.65 at the full run's 2 ms.
    assert 0.5 * bound < difference < bound


def _moving_mass_peak_mm() -> float:
    """Peak midspan deflection (mm) of the §4.1.1 moving mass, from the independent solve_ivp
    solution of the moving-mass equations (3 modes; mode 4 has a node at midspan)."""
    from validation.test_moving_mass import MODES, reference_solution

    sol = reference_solution()
    t = np.linspace(0.0, sol.t[-1], 200001)
    return float((np.sin(np.arange(1, MODES + 1) * np.pi / 2) @ sol.sol(t)[:MODES]).max()) * 1e3


def test_moving_force_and_mass(quick_report):
    rows = _table(quick_report)
    force = _value(rows, "4.1.1", "max midspan deflection", "moving force (simulated)")
    series = _value(rows, "4.1.1", "max midspan deflection", "moving force (Fryba series)")
    mass = _value(rows, "4.1.1", "max midspan deflection", "moving mass (simulated)")
    static = _value(rows, "4.1.1", "max midspan deflection", "static, load at midspan (PL^3/48EI)")
    # P L^3 / (48 E I) for 70 kg, g = 9.81, L = 10 m, E = 2.07e11 Pa, I = 1.04e-6 m^4
    assert static == pytest.approx(70 * 9.81 * 1e3 / (48 * 2.07e11 * 1.04e-6) * 1e3, rel=1e-5)
    # quick mode, dt = 5 ms: the moving force is 1.2e-3 below Frýba's series; the same step
    # bounds the moving mass against its own independent solution (solve_ivp of the
    # moving-mass equations, tests/validation/test_moving_mass.py; measured 4e-4), which the
    # moving force, 0.8 % away, would not meet
    assert force == pytest.approx(series, rel=2e-3)
    assert mass == pytest.approx(_moving_mass_peak_mm(), rel=2e-3)
    assert static < mass < force


@pytest.mark.parametrize(("alpha", "daf"), [(0.25, 1.258), (0.5, 1.705)])
def test_fryba_series_amplification(alpha, daf):
    # Frýba (1972): midspan dynamic amplification of a moving force on an undamped simply
    # supported beam at speed ratio alpha = v / v_cr, v_cr = omega_1 L / pi.
    length, ei, rho_a, force = 10.0, 2.07e11 * 1.04e-6, 7800 * 9e-4, 1000.0
    omega_1 = (math.pi / length) ** 2 * math.sqrt(ei / rho_a)
    speed = alpha * omega_1 * length / math.pi
    t = np.linspace(0.0, length / speed, 20001)
    w = studies.fryba_midspan_deflection(t, length, ei, rho_a, force, speed)
    assert w.max() / (force * length**3 / (48 * ei)) == pytest.approx(daf, abs=1e-3)


def test_rigid_pendulum_closed_form_matches_ode_solver():
    scenario = cranedyn.load_scenario(studies.example_path("swing_validation_6m.toml"))
    motion = trolley_motion(scenario)
    l, g, theta0 = 5.0, 9.81, -0.01
    t = np.linspace(0.0, 70.0, 701)
    closed = studies.rigid_pendulum_swing(t, motion, l, g, theta0)
    edges = np.unique(np.r_[motion.breakpoints, 70.0])
    y, numeric = np.array([theta0, 0.0]), []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        a = motion.evaluate(np.array([0.5 * (lo + hi)])).a[0]
        sol = solve_ivp(
            lambda _, y, a=a: [y[1], -(g * y[0] + a) / l],
            (lo, hi),
            y,
            rtol=1e-11,
            atol=1e-14,
            dense_output=True,
        )
        inside = (t >= lo) & (t < hi) if hi < 70.0 else (t >= lo)
        numeric.append(sol.sol(t[inside])[0])
        y = sol.y[:, -1]
    np.testing.assert_allclose(closed, np.concatenate(numeric), atol=1e-10)


def test_reproduce_cli_is_reentrant_and_deterministic(quick_report, capsys):
    before = (quick_report / "table.csv").read_bytes()
    html_before = (quick_report / "index.html").read_bytes()
    main(["reproduce", "--quick", "--quiet", "--out", str(quick_report)])  # returns on success
    out = capsys.readouterr().out
    assert str(quick_report / "index.html") in out
    assert (quick_report / "table.csv").read_bytes() == before
    assert (quick_report / "index.html").read_bytes() == html_before
    assert not list(quick_report.rglob(".*.tmp"))


def test_plan_covers_the_papers_studies():
    runs = studies.plan()
    # the paper's studies, and the paper-consistent variants of 4.2.1 and 4.2.3
    assert {k.split("/")[0] for k in runs} == {*studies.STUDIES, "4.2.1p", "4.2.3p"}
    lengths = {
        s.payload.cable_length
        for k, s in runs.items()
        if k.startswith("4.2.3") and s.simulation.model == "pendulum"
    }
    assert min(lengths) == 6.0 and max(lengths) == 22.0  # the paper's 6-22 m
    for profile in studies.PROFILES:
        without = runs[f"4.2.3/{profile}/without"]
        with_swing = runs[f"4.2.3/{profile}/l=6"]
        # a fair comparison (section 4.2.3): the same total mass and the same motion
        assert without.simulation.model == "mass"
        assert without.motion == with_swing.motion
        assert without.trolley.mass + without.payload.mass == pytest.approx(
            with_swing.trolley.mass + with_swing.payload.mass
        )
    for speed in studies.PAPER_SPEEDS_MAX_DEFLECTION_MM:  # the variant changes only the start
        variant, as_run = runs[f"4.2.1p/v={speed:g}"], runs[f"4.2.1/v={speed:g}"]
        assert variant.replace(studies.PAPER_CONSISTENT_SPEEDS) == variant
        assert as_run.replace(studies.PAPER_CONSISTENT_SPEEDS) == variant
    short = runs["4.2.3p/ramp/l=6"]
    assert short.motion.accel_time == studies.PAPER_CONSISTENT_ACCEL_TIME
    assert short.replace({"motion.accel_time": 5.0}) == runs["4.2.3/ramp/l=6"].replace(
        {"simulation.duration": short.simulation.duration}
    )
    assert runs["4.2.2/constant"].motion.accel_time == pytest.approx(
        2 * math.pi * math.sqrt(20.0 / 9.8), rel=1e-6
    )


def test_plan_on_a_user_crane(qd300):
    crane = qd300.replace(
        {"girder.length": 20.0, "motion.distance": 15.0, "trolley.mass": 5e4, "title": "mine"}
    )
    runs = studies.plan(quick=True, crane=crane)
    s = runs["4.2.1/v=0.25"]
    assert s.girder.length == 20.0 and s.trolley.mass == 5e4
    assert s.motion.start + s.motion.distance <= 20.0
    assert runs["4.1.1/mass"].girder.length == 10.0  # the validation cases keep their beams


def test_report_on_a_user_crane_says_so(quick_report):
    rows = [
        {**r, "value": float(r["value"]), "paper": float(r["paper"]) if r["paper"] else None}
        for r in _table(quick_report)
    ]
    page = report.render_html(rows, [], False, "study", crane="my 50 t crane")
    assert "my 50 t crane" in page
    assert "chosen to match the paper" not in page  # the assumed-set remark is not repeated


def test_difference_figures_have_one_panel_per_cable_and_fig5_zooms_on_each_peak():
    res = studies.run_studies(studies.plan(quick=True), quick=True)
    figures = dict(report.study_figures(res))
    for profile, number in (("constant", "08"), ("sine", "11"), ("ramp", "12")):
        cables = sorted(k for k in res.runs if k.startswith(f"4.2.3/{profile}/l="))
        fig = figures[f"fig{number}_difference_{profile}"]
        panels = [ax for ax in fig.axes if ax.lines]
        assert len(panels) == len(cables)
        for ax, key in zip(
            panels, sorted(cables, key=lambda k: float(k.rsplit("=")[1])), strict=True
        ):
            t, d = res.differences[key]
            assert ax.get_title().startswith("l = " + key.rsplit("=", 1)[1] + " m")
            np.testing.assert_allclose(ax.lines[0].get_ydata(), np.asarray(d) * 1e3)
    fig5 = figures["fig05_speeds"]
    zooms = [ax for ax in fig5.axes if "near its maximum" in ax.get_title()]
    speeds = [k for k in res.runs if k.startswith("4.2.1/")]
    assert len(zooms) == len(speeds) == 3
    for ax, key in zip(zooms, speeds, strict=True):
        r = res.runs[key]
        t_peak = float(r.time[int(np.argmax(r.midspan_deflection))])
        lo, hi = ax.get_xlim()
        # each panel is centred on its own run's peak and shows a neighbourhood of it, not the
        # whole run squeezed into a sliver of the deflection axis
        assert lo < t_peak < hi and abs((lo + hi) / 2 - t_peak) < 1e-9
        assert 0.04 * r.time[-1] <= hi - lo <= 0.5 * r.time[-1]
        y0, y1 = ax.get_ylim()
        peak = r.summary()["max_midspan_deflection_m"] * 1e3
        assert y0 < peak < y1 and y1 - y0 < 0.2 * peak
    assert len({ax.get_xlim() for ax in zooms}) == 3  # the peaks come at different times


def test_reproduce_on_another_crane_sets_no_paper_deflection_beside_it(qd300):
    crane = qd300.replace({"trolley.mass": 5e4, "payload.mass": 1e5, "title": "mine"})
    res = studies.run_studies(studies.plan(quick=True, crane=crane), quick=True, crane="mine")
    rows = studies.table_rows(res)
    speeds = [r for r in rows if r["study"] == "4.2.1"]
    assert speeds and all(r["paper"] is None for r in speeds)
    assert all("the paper's crane differs" in r["note"] for r in speeds)
    # the motion's own numbers (peak accelerations) do not depend on the crane: still compared
    assert all(r["paper"] is not None for r in rows if r["quantity"] == "peak trolley acceleration")
    fig5 = dict(report.study_figures(res))["fig05_speeds"]
    assert not any("paper" in t.get_text() for ax in fig5.axes for t in ax.texts)
    paragraph = report.study_paragraphs(rows, crane="mine")["4.2.1"]
    assert "34.65" not in paragraph and "not set beside" in paragraph


# -- the paper-consistent variants: the paper's two trends, reproduced -------------------------
VARIANT = studies.PAPER_CONSISTENT + ": "
SPEEDS = tuple(studies.PAPER_SPEEDS_MAX_DEFLECTION_MM)


def test_paper_consistent_speeds_rise_like_the_papers(quick_report):
    """Fig. 5: with a rest start and 1.3 % damping the maxima rise with speed by the paper's
    0.04 mm (34.65 -> 34.69 mm, each given to 0.01 mm, so 0.04 ± 0.01 mm); the runs as the
    example starts them (static) are flat. The variant keeps a 10 ms step in quick mode."""
    rows = _table(quick_report)
    rising = [_value(rows, "4.2.1", VARIANT + "max midspan deflection", f"v_max = {v:g} m/s")
              for v in SPEEDS]  # fmt: skip
    flat = [_value(rows, "4.2.1", "max midspan deflection", f"v_max = {v:g} m/s") for v in SPEEDS]
    assert rising[0] < rising[1] < rising[2]
    assert rising[2] - rising[0] == pytest.approx(0.04, abs=0.01)
    assert max(flat) - min(flat) < 0.005


def test_paper_consistent_short_acceleration_makes_the_shortest_cable_differ_most(quick_report):
    """Figs. 8, 11, 12 with t_a = 1.5 s: the 6 m cable differs most, in every profile. Size,
    for the constant curve (small angles, rigid support, the girder following the load
    quasi-statically): the acceleration leaves a swing A = (2a₀/g)|sin(ωt_a/2)|, ω = √(g/l),
    and the swing changes the wheel load by m_p g A² (at 2ω, far below the girder's
    frequency), so the largest difference is δ m_p A²/m with δ the static midspan deflection
    under m g at midspan. The ratio 6 m / 22 m of that estimate needs only A; the value itself
    leaves out the deceleration's pulse and the girder's dynamics: 25 %."""
    rows = _table(quick_report)
    quantity = VARIANT + "max |with - without swing| midspan deflection"
    for profile in studies.PROFILES:
        short = _value(rows, "4.2.3", quantity, f"{profile}, l = 6 m")
        long_ = _value(rows, "4.2.3", quantity, f"{profile}, l = 22 m")
        assert short > 2.5 * long_, profile
    qd = cranedyn.load_scenario(studies.example_path("qd300t31m.toml"))
    g, m_p, m = qd.simulation.gravity, qd.payload.mass, qd.trolley.mass + qd.payload.mass
    gd = qd.girder
    static_mm = m * g * gd.length**3 / (48 * gd.youngs_modulus * gd.second_moment) * 1e3
    t_a = studies.PAPER_CONSISTENT_ACCEL_TIME
    a0 = qd.motion.max_speed / t_a

    def estimate(length: float) -> float:
        amplitude = 2 * a0 / g * abs(math.sin(math.sqrt(g / length) * t_a / 2))
        return static_mm * m_p * amplitude**2 / m

    short = _value(rows, "4.2.3", quantity, "constant, l = 6 m")
    long_ = _value(rows, "4.2.3", quantity, "constant, l = 22 m")
    assert short / long_ == pytest.approx(estimate(6.0) / estimate(22.0), rel=0.05)
    assert short == pytest.approx(estimate(6.0), rel=0.25)
    assert long_ == pytest.approx(estimate(22.0), rel=0.25)
    # with the 5 s of section 4.2.1 the 6 m cable is left nearly still: the trend is absent,
    # and the swing changes the deflection by less than 0.1 % of its maximum (the paper's
    # "negligible")
    as_run = "max |with - without swing| midspan deflection"
    largest = max(float(r["value"]) for r in rows if r["quantity"] == as_run)
    assert largest < 1e-3 * _value(rows, "4.2.1", "max midspan deflection", "v_max = 0.4167 m/s")
    assert _value(rows, "4.2.3", as_run, "constant, l = 6 m") < _value(
        rows, "4.2.3", as_run, "constant, l = 22 m"
    )
