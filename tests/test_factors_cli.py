"""``cranedyn factors``: the simulated factors beside the standards, as text, JSON and figures."""

from __future__ import annotations

import json

import pytest
import tomli_w
from scenario_keys import EXAMPLES

import cranedyn
from cranedyn.cli import main
from cranedyn.model.lifting import LIFTING_KEYS


def _short(tmp_path, name, **changes):
    scenario = cranedyn.load_scenario(EXAMPLES / name).replace(
        {"simulation.dt": 2e-3, "simulation.modes": 4, **changes}
    )
    path = tmp_path / name
    path.write_text(tomli_w.dumps(scenario.to_dict()))
    return path


def _run(capsys, *args):
    with pytest.raises(SystemExit) as info:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def test_factors_json_for_a_lift_off(tmp_path, capsys):
    path = _short(tmp_path, "lift_off.toml", **{"simulation.duration": 2.0})
    main(["factors", str(path), "--hoisting-class", "hc2", "--drive-class", "HD4", "--json"])
    report = json.loads(capsys.readouterr().out)
    summary = report["summary"]
    assert set(LIFTING_KEYS) <= set(summary)
    assert summary["phi3_simulated"] is None and summary["phi5_simulated"] is None
    phi2 = report["phi2"]
    assert phi2["first_peak"] == summary["phi2_first_peak"] > 1.0
    assert phi2["lift_off_time_s"] == summary["lift_off_time_s"] > 0
    # HD4: v_h = 0.5 v_h,max; HC2: φ2 = 1.10 + 0.34 v_h
    (row,) = phi2["standard"]
    assert row["hoisting_class"] == "HC2"
    assert row["hoisting_speed_m_s"] == pytest.approx(0.5 * 0.1333)
    assert row["phi2"] == pytest.approx(1.10 + 0.34 * 0.5 * 0.1333)
    assert phi2["class_of_first_peak"] in ("HC1", "HC2", "HC3", "HC4", "above HC4")
    curve = report["phi2_speed_curve"]
    assert len(curve["speed_m_s"]) == 6 and all(v is not None for v in curve["phi2_first_peak"])
    # faster hoisting, larger φ2 (the closed form 1 + v ω / g is linear in v)
    assert curve["phi2_first_peak"] == sorted(curve["phi2_first_peak"])


def test_factors_text_and_figures_for_a_release(tmp_path, capsys):
    path = _short(tmp_path, "grab_release.toml", **{"simulation.duration": 1.5})
    plots = tmp_path / "plots"
    main(["factors", str(path), "--plot", str(plots), "--quiet"])
    text = capsys.readouterr().out
    assert "phi3, release of 60 % of the load" in text and "phi2" not in text
    assert (plots / "lift_off.png").stat().st_size > 10_000
    assert not (plots / "phi2_speed.png").exists()


def test_factors_of_a_trolley_move_reports_phi5_and_nulls(tmp_path, capsys):
    path = _short(tmp_path, "qd300t31m.toml", **{"simulation.duration": 8.0})
    main(["factors", str(path), "--json"])
    report = json.loads(capsys.readouterr().out)
    s = report["summary"]
    assert s["phi2_simulated"] is None and s["lift_off_time_s"] is None
    assert s["phi3_simulated"] is None and s["phi5_simulated"] > 1.0
    assert report["phi5"]["simulated"] == s["phi5_simulated"]
    assert "phi2" not in report and "phi3" not in report


def test_plot_must_be_a_folder(tmp_path, capsys):
    target = tmp_path / "file.png"
    target.write_text("x")
    for folder in (target, target / "figures"):  # the file itself, or a folder inside it
        code, _, err = _run(capsys, "factors", EXAMPLES / "lift_off.toml", "--plot", folder)
        assert code == 2 and err.startswith("error: --plot") and err.count("\n") == 1
        assert str(target) in err


def test_every_factor_figure_has_units_and_a_title(tmp_path):
    from cranedyn.analysis.factor_report import phi2_speed_curve
    from cranedyn.viz.factors import plot_drive_force, plot_lift_off, plot_phi2_curve

    scenario = cranedyn.load_scenario(EXAMPLES / "lift_off.toml").replace(
        {"simulation.dt": 2e-3, "simulation.modes": 2, "simulation.duration": 1.5}
    )
    run = cranedyn.simulate(scenario)
    curve = phi2_speed_curve(scenario, factors=(0.5, 1.0))
    for fig in (plot_lift_off(run), plot_phi2_curve(curve), plot_drive_force(run)):
        for ax in fig.axes:
            if ax.get_ylabel():
                assert "(" in ax.get_ylabel()  # a unit in brackets
        assert any(ax.get_title() for ax in fig.axes)
        assert any(ax.get_legend() is not None for ax in fig.axes)
