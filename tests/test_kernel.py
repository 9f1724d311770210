"""The compiled kernel against the readable reference integrator, and output decimation.

The reference (:mod:`cranedyn.solve.reference`) is the independent answer here: it builds the dense
Jacobians of :mod:`cranedyn.model.crane` and solves them with LAPACK, while the kernel never forms a
matrix (Sherman–Morrison and a Schur complement, mode shapes by recurrence). Both integrate the
same discrete equations, so they must agree to round-off.

Tolerance: 1e-10 relative to the largest magnitude of each time history. Raw girder
velocities and accelerations of the high modes are compared against their natural scales
ω_i |q_i| and ω_i² |q_i| instead: a modal acceleration is the small difference of the large
elastic force m_b ω_i² q_i and the load, so its round-off is eps · ω_i² |q_i|, which for mode 10
of the QD-300t girder (ω_10 ≈ 6000 rad/s) is about 1e-6 of |q̈_10| itself, whichever solver.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cranedyn
from cranedyn.model.girder import ModalGirder
from cranedyn.result import STEP_EXTREMES
from cranedyn.solve import reference as newmark
from cranedyn.solve.simulate import INTEGRATORS, prepare

RTOL = 1e-10
KERNEL_MODELS = ("force", "mass", "pendulum", "elastic_pendulum")
#: the elastic rope's stiffness (N; k = EA / cable_length), harmless for the other models
ROPE = {"payload.rope_EA": 2.0e9, "payload.rope_damping": 1.0e4}

#: short moves of every profile on the QD-300t/31m crane; ``uniform`` runs off the span
PROFILES = {
    "constant": {"motion.distance": 3.0, "motion.accel_time": 2.0, "motion.max_speed": 0.5},
    "ramp": {"motion.distance": 3.0, "motion.accel_time": 2.0, "motion.max_speed": 0.5},
    "sine": {"motion.distance": 3.0, "motion.accel_time": 2.0, "motion.max_speed": 0.5},
    "uniform": {
        "motion.start": 28.0,
        "motion.max_speed": 2.0,
        "motion.distance": 6.0,
        "motion.accel_time": None,
    },
    "table": {
        "motion.start": None,
        "motion.max_speed": None,
        "motion.accel_time": None,
        "motion.distance": None,
        "motion.times": [0.0, 1.5, 3.0, 4.5],
        "motion.positions": [3.0, 4.0, 6.5, 7.0],
    },
}

#: the other options, rotated over the cases so that each appears with every model
VARIANTS = [
    {"girder.damping_ratio": 0.0, "simulation.initial_girder": "static"},
    {"girder.damping_ratio": 0.02, "simulation.initial_girder": "rest"},
    {
        "girder.damping_ratio": 0.05,
        "simulation.initial_girder": "static",
        "payload.initial_angle": 0.2,
        "payload.initial_rate": -0.1,
    },
]


def scenario_for(qd300, model: str, profile: str, variant: dict, **extra) -> cranedyn.Scenario:
    data = qd300.to_dict()
    data["motion"] = {"profile": profile, "start": 2.0}
    changes = {
        "simulation.model": model,
        "simulation.modes": 6,
        "simulation.dt": 0.02,
        **ROPE,
        **PROFILES[profile],
        **variant,
        **extra,
    }
    for dotted, value in changes.items():
        section, key = dotted.split(".")
        if value is None:
            data[section].pop(key, None)
        else:
            data[section][key] = value
    return cranedyn.load_scenario(data)


def assert_same_run(kernel: cranedyn.Result, reference: cranedyn.Result) -> None:
    np.testing.assert_array_equal(kernel.time, reference.time)
    for name, ref in reference.histories.items():
        scale = np.max(np.abs(ref))
        err = np.max(np.abs(kernel.histories[name] - ref))
        assert err <= RTOL * scale, f"{name}: {err:.3g} > {RTOL} * {scale:.3g}"
    q_ref = reference.modal_coordinates
    err = np.max(np.abs(kernel.modal_coordinates - q_ref), axis=0)
    assert np.all(err <= RTOL * np.max(np.abs(q_ref), axis=0))
    ks, rs = kernel.summary(), reference.summary()
    assert ks.keys() == rs.keys()
    # The girder's speed at the stop can be a near-cancellation (a girder almost at rest):
    # compare it on the scale of the speeds the run has, deflection times the top frequency.
    omega = ModalGirder.from_scenario(reference.scenario).omega
    speed_scale = np.max(np.abs(reference.trolley_deflection)) * omega[-1]
    for key, ref in rs.items():
        if key == "trolley_deflection_rate_at_stop_m_s" and ref is not None:
            assert ks[key] == pytest.approx(ref, rel=RTOL, abs=RTOL * speed_scale), key
        elif isinstance(ref, float):
            assert ks[key] == pytest.approx(ref, rel=RTOL, abs=1e-300), key
        else:
            assert ks[key] == ref, key


def both(scenario: cranedyn.Scenario) -> tuple[cranedyn.Result, cranedyn.Result]:
    kernel = cranedyn.simulate(scenario.replace({"simulation.integrator": "kernel"}))
    reference = cranedyn.simulate(scenario.replace({"simulation.integrator": "reference"}))
    assert kernel.stats["integrator"] == "kernel"
    assert reference.stats["integrator"] == "reference"
    return kernel, reference


CASES = [
    (model, profile, VARIANTS[(i + j) % len(VARIANTS)])
    for i, model in enumerate(KERNEL_MODELS)
    for j, profile in enumerate(PROFILES)
]


@pytest.mark.parametrize(
    ("model", "profile", "variant"), CASES, ids=[f"{m}-{p}" for m, p, _ in CASES]
)
def test_kernel_matches_reference(qd300, model, profile, variant):
    kernel, reference = both(scenario_for(qd300, model, profile, variant))
    assert_same_run(kernel, reference)
    if profile == "uniform":  # the trolley really leaves the span, and the wheel load vanishes
        assert reference.wheel_load[-1] == 0.0 and reference.wheel_load[0] > 0.0


@pytest.mark.parametrize("model", KERNEL_MODELS)
def test_raw_trajectory_matches_reference(qd300, model):
    """The registry entry ``INTEGRATORS["kernel"]`` against ``newmark.integrate``, raw state."""
    scenario = scenario_for(qd300, model, "ramp", VARIANTS[2], **{"simulation.modes": 10})
    args = prepare(scenario)[:5]
    fast, slow = INTEGRATORS["kernel"](*args), newmark.integrate(*args)
    omega = args[0].omega
    n = len(omega)
    q_max = np.max(np.abs(slow.u[:, :n]), axis=0)
    for name, power in (("u", 0), ("vel", 1), ("acc", 2)):
        a, b = getattr(fast, name), getattr(slow, name)
        scale = np.max(np.abs(b), axis=0)
        scale[:n] = np.maximum(scale[:n], omega**power * q_max)
        assert np.all(np.max(np.abs(a - b), axis=0) <= RTOL * scale), name
    np.testing.assert_array_equal(fast.iterations, slow.iterations)


def test_girder_rounding_explains_raw_acceleration_difference(qd300):
    """Why the raw high-mode accelerations are compared on the scale ω² |q|: relative to
    |q̈_10| alone, kernel and reference differ by far more than 1e-10, while the solution
    itself (q, the histories) agrees to 1e-14."""
    scenario = scenario_for(qd300, "force", "constant", VARIANTS[0], **{"simulation.modes": 10})
    args = prepare(scenario)[:5]
    fast, slow = INTEGRATORS["kernel"](*args), newmark.integrate(*args)
    rel_acc = np.max(np.abs(fast.acc[:, 9] - slow.acc[:, 9])) / np.max(np.abs(slow.acc[:, 9]))
    rel_q = np.max(np.abs(fast.u[:, 9] - slow.u[:, 9])) / np.max(np.abs(slow.u[:, 9]))
    assert rel_q < 1e-12 < 1e-9 < rel_acc


@settings(
    max_examples=8,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    model=st.sampled_from(KERNEL_MODELS),
    profile=st.sampled_from(("constant", "ramp", "sine")),
    payload=st.floats(1e3, 5e5),
    trolley=st.floats(1e3, 2e5),
    cable=st.floats(2.0, 25.0),
    speed=st.floats(0.1, 1.0),
    modes=st.integers(1, 12),
    dt=st.sampled_from((0.01, 0.02, 0.05)),
    damping=st.sampled_from((0.0, 0.03)),
    angle=st.floats(-0.5, 0.5),
    rest=st.booleans(),
)
def test_kernel_matches_reference_generated(
    qd300, model, profile, payload, trolley, cable, speed, modes, dt, damping, angle, rest
):
    scenario = qd300.replace(
        {
            "simulation.model": model,
            "motion.profile": profile,
            "payload.mass": payload,
            "trolley.mass": trolley,
            "payload.cable_length": cable,
            "payload.initial_angle": angle,
            "motion.max_speed": speed,
            "motion.accel_time": 1.0,
            "motion.distance": 2.0 * speed,
            "simulation.modes": modes,
            "simulation.dt": dt,
            "girder.damping_ratio": damping,
            "simulation.initial_girder": "rest" if rest else "static",
            **ROPE,
        }
    )
    assert_same_run(*both(scenario))


# -- failures ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "changes",
    [
        {"simulation.max_newton_iter": 1},  # Newton cannot converge in one iteration
        {"simulation.max_newton_iter": 3, "payload.initial_angle": 3.0, "simulation.dt": 0.25},
        # overflows in the first step: a non-finite acceleration (on a girder at rest, since
        # the static girder under a payload released at this rate would already be infinite)
        {"payload.initial_rate": 1e160, "simulation.initial_girder": "rest"},
    ],
    ids=["newton-first-step", "newton-later", "diverged"],
)
def test_failures_are_the_same(short_qd300, changes):
    messages = []
    for integrator in ("kernel", "reference"):
        scenario = short_qd300.replace({**changes, "simulation.integrator": integrator})
        with pytest.raises(cranedyn.SimulationError) as info:
            cranedyn.simulate(scenario)
        messages.append((str(info.value), info.value.time))
    assert messages[0] == messages[1]
    assert f"t = {messages[0][1]:.6g} s" in messages[0][0]


def test_newton_failure_names_a_later_time(short_qd300):
    """The failing case above fails after the start, so "when" is really checked."""
    scenario = short_qd300.replace(
        {"simulation.max_newton_iter": 3, "payload.initial_angle": 3.0, "simulation.dt": 0.25}
    )
    with pytest.raises(cranedyn.SimulationError) as info:
        cranedyn.simulate(scenario)
    assert info.value.time > 4.0  # a large swing that Newton loses track of after 4 s


# -- decimation ----------------------------------------------------------------------------
@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_output_every_keeps_rows_and_exact_extremes(qd300, integrator):
    scenario = scenario_for(
        qd300,
        "pendulum",
        "sine",
        VARIANTS[2],
        **{"simulation.integrator": integrator, "simulation.duration": 9.0},
    )
    full = cranedyn.simulate(scenario)
    every = 7
    thin = cranedyn.simulate(scenario.replace({"simulation.output_every": every}))
    n = full.stats["steps"]
    rows = np.append(np.arange(0, n + 1, every), n) if n % every else np.arange(0, n + 1, every)
    np.testing.assert_array_equal(thin.time, full.time[rows])
    assert thin.time[-1] == full.time[-1]  # the last step is always kept
    for name, values in full.histories.items():
        np.testing.assert_array_equal(thin.histories[name], values[rows], err_msg=name)
    np.testing.assert_array_equal(thin.modal_coordinates, full.modal_coordinates[rows])
    # The step extremes are taken over all steps: the same as the full run's ...
    thin_summary, full_summary = thin.summary(), full.summary()
    for key in (*STEP_EXTREMES, "steps", "duration_s", "trolley_stop_time_s"):
        assert thin_summary[key] == full_summary[key], key
    # ... which the kept rows alone would miss (so the check above can fail).
    assert np.max(thin.rope_tension) < full.summary()["max_rope_tension_N"]
    after = full.time >= full.stop_time
    assert thin.summary()["max_abs_swing_after_stop_rad"] == np.max(np.abs(full.swing_angle[after]))


def test_decimated_extremes_survive_netcdf(short_qd300, tmp_path):
    result = cranedyn.simulate(short_qd300.replace({"simulation.output_every": 9}))
    back = cranedyn.open_result(result.to_netcdf(tmp_path / "thin.nc"))
    for key in STEP_EXTREMES:
        assert back.summary()[key] == result.summary()[key], key


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"simulation.output_every": 0}, "simulation.output_every"),
        ({"simulation.integrator": "fast"}, "simulation.integrator"),
    ],
)
def test_bad_settings_are_one_line_errors(short_qd300, changes, field):
    with pytest.raises(cranedyn.ScenarioError) as info:
        short_qd300.replace(changes)
    message = str(info.value)
    assert "\n" not in message and message.startswith(field)


# -- imports, cache, memory (subprocesses: a fresh interpreter each) ----------------------
def run_python(code: str, **env: str) -> str:
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env={**os.environ, **env},
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_import_does_not_load_numba():
    out = run_python(
        """
        import sys, cranedyn, cranedyn.cli, cranedyn.solve.simulate
        print("numba" in sys.modules)
        """
    )
    assert out.strip() == "False"


def test_second_run_uses_the_compiled_cache(tmp_path, short_qd300):
    """The kernel is compiled once per machine: after this process has run it, a new process
    loads it from numba's cache (written where the user can write) instead of compiling."""
    from cranedyn.solve import kernel as kernels

    cranedyn.simulate(short_qd300)
    cache = Path(kernels._run_case.stats.cache_path)
    assert os.access(cache, os.W_OK) and list(cache.glob("kernel._run_case-*.nbi"))
    path = tmp_path / "s.toml"
    path.write_text(short_qd300.to_toml())
    out = run_python(
        f"""
        import json, cranedyn
        from cranedyn.solve import kernel as kernels
        cranedyn.simulate({str(path)!r})
        stats = kernels._run_case.stats
        print(json.dumps([sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]))
        """
    )
    hits, misses = json.loads(out)
    assert hits >= 1 and misses == 0


def test_one_hour_run_with_decimated_output_stays_under_200_mb(qd300, short_qd300, tmp_path):
    """3.6 million steps at dt = 1 ms: the peak resident memory of the whole process
    (interpreter, numpy, numba and the compiled kernel included) stays below 200 MB.

    A short run first loads the kernel (or compiles it, which by itself briefly takes more
    memory and happens once per machine); the peak is then reset (Linux /proc/self/clear_refs)
    so that it measures the long run."""
    path = tmp_path / "hour.toml"
    path.write_text(
        qd300.replace({"simulation.duration": 3600.0, "simulation.output_every": 1000}).to_toml()
    )
    short = tmp_path / "short.toml"
    short.write_text(short_qd300.to_toml())
    out = run_python(
        f"""
        import json, resource, cranedyn
        cranedyn.simulate({str(short)!r})
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")  # reset the peak resident set size (VmHWM)
        result = cranedyn.simulate({str(path)!r})
        status = open("/proc/self/status").read().split("VmHWM:")[1]
        peak = int(status.split()[0]) / 1024
        print(json.dumps([peak, result.stats["steps"], len(result.time)]))
        """
    )
    peak_mb, steps, rows = json.loads(out)
    assert steps >= 3_600_000 and rows == steps // 1000 + 1 + (steps % 1000 > 0)
    assert peak_mb < 200, f"peak RSS {peak_mb:.0f} MB"
