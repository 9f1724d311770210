"""``simulate``: scenario -> motion -> model -> integrator -> Result.

This module only wires the stages together; each stage lives in its own module.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import numerical_failures_as_errors
from ..model.crane import build_model
from ..model.drive import D_A, D_DL, D_GROUNDED, D_SLACK, D_V, D_X, D_Y, D_YD, D_YDD, drive_column
from ..model.girder import ModalGirder
from ..model.lifting import LIFTING_KEYS
from ..motion import (
    MAX_STEPS,
    TimeGrid,
    crane_motion,
    grid_breakpoints,
    rope_length,
    run_duration,
)
from ..result import (
    SPATIAL_EXTREMES,
    SPATIAL_VARIABLES,
    STEP_EXTREMES,
    STOP_STATE,
    Result,
    is_spatial,
    stop_threshold,
)
from ..scenario import Scenario, load_scenario
from .reference import Drive, NewmarkSettings, Trajectory, integrate, output_rows


def kernel_integrate(model, drive: Drive, u0, v0, settings: NewmarkSettings) -> Trajectory:
    """The compiled kernel behind the :func:`~cranedyn.solve.reference.integrate` signature."""
    from .kernel import integrate as compiled  # numba is imported only when asked for

    return compiled(model, drive, u0, v0, settings)


#: integrator name -> function(model, drive, u0, v0, settings) -> Trajectory
INTEGRATORS: dict[str, Callable[..., Trajectory]] = {
    "reference": integrate,
    "kernel": kernel_integrate,
}


def _duration(scenario: Scenario, motion) -> float:
    """The simulated time (s): ``simulation.duration``, or until the move ends."""
    return run_duration(scenario, motion)


def _setup(scenario: Scenario, dt: float | None = None):
    """``(model, motion, grid, u0, v0, settings)``: everything but the sampled motion, on a
    grid of step ``dt`` (s; default ``simulation.dt``)."""
    sim = scenario.simulation
    motion = crane_motion(scenario)
    grid = TimeGrid.build(
        grid_breakpoints(scenario, motion), _duration(scenario, motion), dt or sim.dt
    )
    model = build_model(scenario)
    u0, v0 = model.initial_state(
        # grid point 0 is the first edge, t = 0 (grid.points(0, 1) makes it, at ten times
        # the cost)
        float(motion.evaluate(grid.edges[:1], side=-1).x[0]),
        sim.initial_girder == "static",
        scenario.payload.initial_angle,
        scenario.payload.initial_rate,
    )
    settings = NewmarkSettings(
        sim.newmark_gamma, sim.newmark_beta, sim.newton_tol, sim.max_newton_iter
    )
    return model, motion, grid, u0, v0, settings


def hoist_and_release(scenario: Scenario) -> dict:
    """The prescribed inputs beyond the trolley's motion, as :meth:`Drive.sample` takes them:
    ``rope`` (the hoist's rope length, None if it holds) and ``release`` ((time, mass) of a
    sudden release, or None)."""
    rope = rope_length(scenario)
    p = scenario.payload
    release = None if p.release_time is None else (p.release_time, p.release_mass)
    return {"rope": rope if rope.moves else None, "release": release}


def prepare(scenario: Scenario, dt: float | None = None):
    """Everything an integrator needs: ``(model, drive, u0, v0, settings, motion)``, at step
    ``dt`` (s; default ``simulation.dt``)."""
    model, motion, grid, u0, v0, settings = _setup(scenario, dt)
    drive = Drive.sample(
        motion,
        grid.points(0, grid.n_steps + 1),
        scenario.girder.length,
        **hoist_and_release(scenario),
    )
    return model, drive, u0, v0, settings, motion


def lift_off_time(events) -> float | None:
    """The time (s) of the first ``lift_off`` event of a run, or None."""
    return next((t for t, name in events if name == "lift_off"), None)


def histories(model, drive: Drive, traj: Trajectory) -> dict[str, np.ndarray]:
    """Physical time histories at the grid points from a raw trajectory."""
    # Row 0 uses the start-of-run limits; row k >= 1 the end of step k - 1.
    rows = np.concatenate([drive.start[:1], drive.end])
    if traj.contact is not None:
        rows[:, D_GROUNDED], rows[:, D_SLACK] = traj.contact.T
    on = np.concatenate([drive.on_span[:1], drive.on_span])
    points = model.points(rows, on)
    q = traj.u[:, : model.N]
    girder: ModalGirder = model.girder
    out = model.outputs(traj.acc, traj.u, traj.vel, points)
    spatial = {
        "bridge_position": drive_column(rows, D_Y),
        "bridge_velocity": drive_column(rows, D_YD),
        "bridge_acceleration": drive_column(rows, D_YDD),
        "swing_angle_y": out.get("swing_angle_y", np.zeros(len(rows))),
        "swing_rate_y": out.get("swing_rate_y", np.zeros(len(rows))),
        **lateral_histories(model, rows, traj, out),
    }
    under = np.sum(points.phi * q, axis=-1)
    # The load's depth below the girder's undeformed line, and its rise from t = 0.
    depth = under + out["payload_depth"]
    return {
        "trolley_position": rows[:, D_X],
        "trolley_velocity": rows[:, D_V],
        "trolley_acceleration": rows[:, D_A],
        "midspan_deflection": girder.deflection(q, girder.length / 2),
        "trolley_deflection": np.sum(points.phi * q, axis=-1),
        "swing_angle": out["swing_angle"],
        "swing_rate": out["swing_rate"],
        "wheel_load": out["wheel_load"],
        "rope_tension": out["rope_tension"],
        "midspan_moment": girder.moment(q, girder.length / 2),
        "rope_length": model.block.l + rows[:, D_DL],
        "load_height": depth[0] - depth,
        "drive_force": out["drive_force"],
        **spatial,
    }


def lateral_histories(model, rows: np.ndarray, traj: Trajectory, out: dict) -> dict:
    """``lateral_midspan_deflection`` (m, + toward +y; 0 on a laterally rigid girder),
    ``lateral_wheel_force`` ``H = T sin θy − m_c b`` (N, the trolley's horizontal force on the
    girder, b = Ÿ + V̈ its lateral acceleration; 0 without the swing across the girder) and
    ``bridge_drive_force`` (N, :func:`cranedyn.model.lateral.bridge_drive_force`) and
    ``lateral_midspan_moment`` (N m, :func:`cranedyn.model.lateral.lateral_midspan_moment`; 0
    on a laterally rigid girder)."""
    from ..model.lateral import bridge_drive_force, lateral_midspan_moment

    n = len(rows)
    bridge = rows[:, D_YDD] if rows.shape[1] > D_YDD else np.zeros(n)  # narrow: no bridge
    b = out.get("lateral_acceleration", bridge)
    force = -model.m_c * b
    if "swing_angle_y" in out:
        force = force + out["rope_tension"] * np.sin(out["swing_angle_y"])
    lateral = getattr(model, "lateral", None)
    deflection, vibration, moment = np.zeros(n), np.zeros(n), np.zeros(n)
    if lateral is not None:
        o = model.N + model.block.size
        r = traj.u[:, o:]
        deflection = lateral.deflection(r, lateral.length / 2)
        vibration = model.m_b * (traj.acc[:, o:] @ model.c_inertia)
        moment = lateral_midspan_moment(lateral, r, force, rows[:, D_X], bridge)
    return {
        "lateral_midspan_deflection": deflection,
        # 0 without the swing across the girder (as the kernel's rows)
        "lateral_wheel_force": force if "swing_angle_y" in out else np.zeros(n),
        "bridge_drive_force": bridge_drive_force(2 * model.m_b, bridge, force, vibration),
        "lateral_midspan_moment": moment,
    }


def stop_state(model, drive: Drive, traj: Trajectory, swing: dict, stop_time: float | None) -> dict:
    """The summary's :data:`~cranedyn.result.STOP_STATE` from a full trajectory: swing angle,
    swing rate and the girder's speed under the trolley ``Ẇ = φᵀq̇ + v φ'ᵀq`` at the first
    grid point at or after ``stop_time``; empty if the trolley does not stop within the run.
    ``swing`` holds the ``swing_angle`` and ``swing_rate`` histories (:func:`histories`)."""
    duration = float(drive.t[-1])
    if stop_time is None or stop_time > duration:
        return {}
    k = int(np.searchsorted(drive.t, stop_threshold(stop_time, duration), side="left"))
    on = bool(drive.on_span[max(k - 1, 0)])
    point = model.load_point(drive.x[k], drive.v[k], 0.0, on)
    q, qd = traj.u[k, : model.N], traj.vel[k, : model.N]
    girder_rate = point.phi @ qd + drive.v[k] * (point.dphi @ q)
    values = (swing["swing_angle"][k], swing["swing_rate"][k], girder_rate)
    return {key: float(value) for key, value in zip(STOP_STATE, values, strict=True)}


@numerical_failures_as_errors
def simulate(
    scenario: Scenario | Mapping[str, Any] | str | Path,
    progress: Callable[[int, int], None] | None = None,
) -> Result:
    """Run one scenario.

    Parameters
    ----------
    scenario
        A :class:`Scenario`, or anything :func:`load_scenario` accepts.
    progress
        Optional ``progress(done_steps, total_steps)``, called from time to time while the
        integrator runs (if it reports progress) and once at the end.

    With ``simulation.tolerance`` the step is chosen by step doubling until the estimated
    relative error of the max midspan deflection and the residual swing amplitude is within
    it (:mod:`cranedyn.solve.accuracy`); ``simulation.error_estimate`` estimates that error
    for the given dt. Both report ``estimated_error`` in the summary; ``dt_s`` is the step.

    Returns
    -------
    Result
        Time histories on the step grid, and the summary.

    Raises
    ------
    ScenarioError
        The scenario is invalid.
    SimulationError
        The integration diverged or Newton failed; the message says at what time.
    """
    return _simulate_one(load_scenario(scenario), progress)


def _simulate_one(scenario: Scenario, progress=None, output_every: int | None = None) -> Result:
    """:func:`simulate` without the numerical guard, keeping every ``output_every``-th row
    (default ``simulation.output_every``)."""
    sim = scenario.simulation

    def run(dt: float) -> Result:
        return _simulate_at(scenario, dt, progress, output_every)

    if sim.tolerance is not None:
        from . import accuracy

        motion = crane_motion(scenario)
        duration = _duration(scenario, motion)

        def steps_at(dt: float) -> int:
            return TimeGrid.build(grid_breakpoints(scenario, motion), duration, dt).n_steps

        return accuracy.run_to_tolerance(scenario, duration, run, steps_at)
    if sim.error_estimate:
        from . import accuracy

        return accuracy.run_with_estimate(scenario, run)
    return run(sim.dt)


def _simulate_at(
    scenario: Scenario, dt: float, progress, output_every: int | None = None
) -> Result:
    """One run of the scenario at step ``dt`` (s)."""
    if scenario.simulation.integrator == "kernel":
        return _simulate_streamed(scenario, dt, progress, output_every)
    model, drive, u0, v0, settings, motion = prepare(scenario, dt)
    integrator = INTEGRATORS[scenario.simulation.integrator]
    # Integrators that report progress take a ``progress`` keyword; others run silently.
    reports = progress is not None and "progress" in inspect.signature(integrator).parameters
    extra = {"progress": progress} if reports else {}
    traj = integrator(model, drive, u0, v0, settings, **extra)
    if progress is not None:
        progress(drive.n_steps, drive.n_steps)
    hist = histories(model, drive, traj)
    if not is_spatial(scenario):
        hist = {name: values for name, values in hist.items() if name not in SPATIAL_VARIABLES}
    result = Result(
        scenario=scenario,
        time=drive.t,
        modal_coordinates=traj.u[:, : model.N],
        histories=hist,
        stop_time=motion.stop_time,
        stats={
            "steps": drive.n_steps,
            "newton_iterations": int(traj.iterations.sum()),
            "integrator": scenario.simulation.integrator,
            "dt": dt,
            "events": list(traj.events),
        },
        extremes={
            **stop_state(model, drive, traj, hist, motion.stop_time),
            "lift_off_time_s": lift_off_time(traj.events),
        },
    )
    every = output_every or scenario.simulation.output_every
    if every > 1:
        # The summary's maxima over every step, then keep every k-th row (and the last).
        summary = result.summary()
        kept = (*STEP_EXTREMES, *LIFTING_KEYS)
        if is_spatial(scenario):
            kept = (*kept, *SPATIAL_EXTREMES)
        result.extremes = {key: summary[key] for key in kept if key in summary}
        rows = output_rows(drive.n_steps, every)
        result.time = result.time[rows]
        result.modal_coordinates = result.modal_coordinates[rows]
        result.histories = {name: values[rows] for name, values in result.histories.items()}
    return result


def _simulate_streamed(
    scenario: Scenario,
    dt: float | None = None,
    progress=None,
    output_every: int | None = None,
) -> Result:
    """The kernel path at step ``dt`` (s; default ``simulation.dt``), keeping every
    ``output_every``-th row (default ``simulation.output_every``): the motion is sampled
    chunk by chunk and only the kept rows are stored, so memory does not grow with the
    duration when ``output_every`` > 1."""
    from . import kernel as kernels  # numba is imported only when a kernel run is asked for

    dt = dt or scenario.simulation.dt
    model, motion, grid, u0, v0, settings = _setup(scenario, dt)
    run = kernels.run(
        model,
        motion,
        grid,
        scenario.girder.length,
        u0,
        v0,
        settings,
        output_every=output_every or scenario.simulation.output_every,
        stop_time=motion.stop_time,
        progress=progress,
        **hoist_and_release(scenario),
    )
    return _kernel_result(scenario, model, motion, grid, run, dt)


def _kernel_result(scenario: Scenario, model, motion, grid, run, dt: float) -> Result:
    """The Result of a kernel run (:class:`cranedyn.solve.kernel.KernelRun`) at step ``dt``
    (s) on ``grid``; a planar run without the spatial histories and extremes."""
    hist, extremes = run.histories, run.extremes
    if not is_spatial(scenario):
        hist = {name: values for name, values in hist.items() if name not in SPATIAL_VARIABLES}
        extremes = {key: value for key, value in extremes.items() if key not in SPATIAL_EXTREMES}
    return Result(
        scenario=scenario,
        time=run.time,
        modal_coordinates=run.u[:, : model.N],
        histories=hist,
        stop_time=motion.stop_time,
        stats={
            "steps": grid.n_steps,
            "newton_iterations": run.newton_iterations,
            "integrator": "kernel",
            "dt": dt,
            "finite_checked": True,  # the kernel checks every output of every step
            "events": list(run.events),
        },
        extremes={**extremes, "lift_off_time_s": lift_off_time(run.events)},
    )


def simulate_many(
    scenarios: Iterable[Scenario | Mapping[str, Any] | str | Path],
    summary_only: bool = False,
) -> list[Result]:
    """Run several scenarios; the kernel runs the cases that share their payload model and
    number of modes together (:func:`cranedyn.solve.kernel.run_many`).

    Parameters
    ----------
    scenarios
        Each a :class:`Scenario`, or anything :func:`load_scenario` accepts.
    summary_only
        Keep only the first and last rows of the time histories (the summary still covers
        every step, and the runs need no memory for their rows). Scenarios with fatigue
        sections keep every row, which the rainflow count needs.

    Returns
    -------
    list of Result
        In the order of ``scenarios``, each as :func:`simulate` returns it.

    Raises
    ------
    ScenarioError, SimulationError
        As :func:`simulate`, for the first case that fails; the message names the case.
    """
    outcomes = run_cases([load_scenario(s) for s in scenarios], summary_only)
    for i, outcome in enumerate(outcomes):
        if isinstance(outcome, BaseException):
            if outcome.args and isinstance(outcome.args[0], str):
                outcome.args = (f"case {i}: {outcome.args[0]}", *outcome.args[1:])
            raise outcome
    return outcomes


def run_cases(scenarios: Sequence[Scenario], summary_only: bool = False) -> list[Any]:
    """:func:`simulate_many` that never raises for a failing case: its exception takes the
    Result's place in the list (for the sweep workers, where a failing case is data).

    Kernel cases of one payload block (model and swing), one number of modes and one set of
    outputs (with or without a bridge) run together (:func:`cranedyn.solve.kernel.run_many`);
    the others (the reference integrator, a tolerance, an error estimate: several runs each)
    one by one.
    """
    out: list[Any] = [None] * len(scenarios)
    groups: dict[tuple[str, int, str, bool, int], list[int]] = {}
    for i, scenario in enumerate(scenarios):
        sim = scenario.simulation
        if sim.integrator == "kernel" and sim.tolerance is None and not sim.error_estimate:
            key = (sim.model, sim.modes, sim.swing, scenario.bridge is not None, sim.lateral_modes)
            groups.setdefault(key, []).append(i)
            continue
        try:
            out[i] = _guarded_case(scenario, summary_only)
        except Exception as exc:  # noqa: BLE001 - handed back to the caller
            out[i] = exc
    for members in groups.values():
        ran = _kernel_cases([scenarios[i] for i in members], summary_only)
        for i, outcome in zip(members, ran, strict=True):
            out[i] = outcome
    return out


def _kernel_cases(scenarios: Sequence[Scenario], summary_only: bool) -> list[Any]:
    """Kernel runs of one payload model and one number of modes, in one batch."""
    from . import kernel as kernels

    out: list[Any] = [None] * len(scenarios)
    jobs, members, setups = [], [], []
    for i, scenario in enumerate(scenarios):
        try:
            setup = _guarded_setup(scenario)
        except Exception as exc:  # noqa: BLE001 - handed back to the caller
            out[i] = exc
            continue
        model, motion, grid, u0, v0, settings = setup
        every = _rows_every(scenario, summary_only) or scenario.simulation.output_every
        span = scenario.girder.length
        jobs.append(
            kernels.Job(
                model,
                motion,
                grid,
                span,
                u0,
                v0,
                settings,
                every,
                motion.stop_time,
                **hoist_and_release(scenario),
            )  # fmt: skip
        )
        members.append(i)
        setups.append(setup)
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            ran = kernels.run_many(jobs)
    except Exception as exc:  # noqa: BLE001 - e.g. a model without a kernel: every case fails
        ran = [exc] * len(jobs)
    for i, setup, outcome in zip(members, setups, ran, strict=True):
        if isinstance(outcome, BaseException):
            out[i] = outcome
            continue
        scenario = scenarios[i]
        model, motion, grid = setup[:3]
        try:
            result = _kernel_result(scenario, model, motion, grid, outcome, scenario.simulation.dt)
            out[i] = _checked(result)
        except Exception as exc:  # noqa: BLE001 - handed back to the caller
            out[i] = exc
    return out


@numerical_failures_as_errors
def _guarded_setup(scenario: Scenario):
    return _setup(scenario)


@numerical_failures_as_errors
def _checked(result: Result) -> Result:
    """``result`` after the finiteness checks of :func:`simulate`."""
    return result


@numerical_failures_as_errors
def _guarded_case(scenario: Scenario, summary_only: bool) -> Result:
    return _simulate_one(scenario, None, _rows_every(scenario, summary_only))


def _rows_every(scenario: Scenario, summary_only: bool) -> int | None:
    """The ``output_every`` of a summary-only run (rows 0 and the last only), or None."""
    if summary_only and not _summary_needs_rows(scenario):
        return MAX_STEPS + 1  # output_rows keeps the last row
    return None


def _summary_needs_rows(scenario: Scenario) -> bool:
    """Whether the summary of a run is taken from its time histories: the fatigue count (with
    a section modulus), any design quantity the integrators do not take step by step, and
    the lift-off and release factors (``phi2_*``, ``phi3_simulated``: from the rows after the
    event)."""
    p = scenario.payload
    return (
        scenario.section_moduli() is not None
        or "max_midspan_moment_corrected_Nm" not in STEP_EXTREMES
        or p.initial == "grounded"
        or p.release_time is not None
    )
