"""The result of one simulation: labelled time histories, a summary, and file output.

The time histories are plain numpy arrays (so building a Result costs almost nothing); xarray
is imported only by :meth:`Result.to_xarray` and the writers.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .motion.swing import free_swing_amplitude, swing_length

#: name -> (unit, long name) of every time history a Result carries
VARIABLES: dict[str, tuple[str, str]] = {
    "trolley_position": ("m", "trolley position x_c"),
    "trolley_velocity": ("m/s", "trolley speed v"),
    "trolley_acceleration": ("m/s^2", "trolley acceleration a"),
    "midspan_deflection": ("m", "girder deflection at midspan (downward positive)"),
    "trolley_deflection": ("m", "girder deflection under the trolley (downward positive)"),
    "swing_angle": ("rad", "payload swing angle from the downward vertical"),
    "swing_rate": ("rad/s", "payload swing rate"),
    "wheel_load": ("N", "wheel load of the trolley on the girder"),
    "rope_tension": ("N", "rope tension"),
    "midspan_moment": ("N m", "bending moment at midspan (sagging positive)"),
    "rope_length": ("m", "unstretched rope length l (hook to trolley) set by the hoist"),
    "load_height": ("m", "rise of the load above its position at t = 0"),
    "drive_force": ("N", "horizontal force of the trolley drive, m_c a + m_p x_p''"),
}

#: name -> (unit, long name) of the time histories of a spatial run (a ``[bridge]`` section
#: or ``simulation.swing = "spherical"``), beside :data:`VARIABLES`
SPATIAL_VARIABLES: dict[str, tuple[str, str]] = {
    "bridge_position": ("m", "bridge position Y along the runway"),
    "bridge_velocity": ("m/s", "bridge speed along the runway"),
    "bridge_acceleration": ("m/s^2", "bridge acceleration along the runway"),
    "swing_angle_y": ("rad", "payload swing angle across the girder theta_y (+ toward +y)"),
    "swing_rate_y": ("rad/s", "payload swing rate across the girder"),
    "lateral_midspan_deflection": (
        "m",
        "horizontal midspan deflection of the girder (+ toward +y; 0 if laterally rigid)",
    ),
    "lateral_wheel_force": ("N", "horizontal force of the trolley on the girder (+ toward +y)"),
    "bridge_drive_force": (
        "N",
        "force of the bridge drive along the runway: girder at Y'' and its lateral vibration, "
        "trolley, rope pull",
    ),
    "lateral_midspan_moment": (
        "N m",
        "horizontal bending moment at midspan with the static correction of the truncated "
        "modes (+ bending toward +y; 0 if laterally rigid)",
    ),
}


def is_spatial(scenario) -> bool:
    """Whether a scenario's run carries :data:`SPATIAL_VARIABLES` and the spatial summary keys:
    it has a ``[bridge]`` section or a spherical swing."""
    return getattr(scenario, "bridge", None) is not None or (
        scenario.simulation.swing == "spherical"
    )


#: summary keys of a spatial run that the integrators take over every step (``Result.extremes``)
SPATIAL_EXTREMES = (
    "max_abs_swing_angle_y_rad",
    "swing_angle_y_at_stop_rad",
    "swing_rate_y_at_stop_rad_s",
    "max_abs_bridge_acceleration_m_s2",
    "max_bridge_drive_force_N",
    "max_lateral_midspan_deflection_m",
    "max_lateral_midspan_moment_Nm",
)


def bridge_drive_force(scenario, h: dict[str, np.ndarray]) -> np.ndarray:
    """The force (N) the bridge drive delivers along the runway, shape (n,): the run's
    ``bridge_drive_force`` history (:func:`cranedyn.model.lateral.bridge_drive_force`: the
    girder at Ÿ and its lateral vibration, the trolley, the rope's pull). A file written before
    that history existed gives the laterally rigid girder's ``(m_girder + m_c) Ÿ − T sin θy``."""
    if "bridge_drive_force" in h:
        return h["bridge_drive_force"]
    carried = girder_mass(scenario) + scenario.trolley.mass
    return carried * h["bridge_acceleration"] - h["rope_tension"] * np.sin(h["swing_angle_y"])


def girder_mass(scenario) -> float:
    """The girder's mass (kg): twice its modal mass."""
    from .model.girder import ModalGirder

    return 2.0 * ModalGirder.from_scenario(scenario).modal_mass


def spatial_summary(scenario, h, t, stop_time, extremes) -> dict[str, Any]:
    """The summary keys of a spatial run: the swing across the girder, the bridge drive's
    factor φ5 and the lateral deflection (None: the girder is laterally rigid).

    ``residual_swing_amplitude_y_rad`` is the planar definition
    (:func:`~cranedyn.motion.swing.free_swing_amplitude`) applied to θy at the stop (both axes
    at rest), with the rope length there (the hoist's l at ``stop_time``) and the girder's
    vertical speed Ẇ there (the payload's cross term ``−m_p l Ẇ θ̇y sin θy`` at θx = 0, as
    in the girder's plane);
    ``phi5_bridge_simulated`` is max |bridge drive force| / ((m_girder + m_c + m_p)
    max |Ÿ|), None while the bridge does not accelerate."""
    found = {
        "max_abs_swing_angle_y_rad": float(np.abs(h["swing_angle_y"]).max()),
        "max_abs_bridge_acceleration_m_s2": float(np.abs(h["bridge_acceleration"]).max()),
        "max_bridge_drive_force_N": float(np.abs(bridge_drive_force(scenario, h)).max()),
        "max_lateral_midspan_deflection_m": float(
            np.abs(h.get("lateral_midspan_deflection", 0.0)).max()
        ),
        "max_lateral_midspan_moment_Nm": float(np.abs(h.get("lateral_midspan_moment", 0.0)).max()),
    }
    if stop_time is not None:
        first = int(np.argmax(t >= stop_threshold(stop_time, float(t[-1]))))
        found["swing_angle_y_at_stop_rad"] = float(h["swing_angle_y"][first])
        found["swing_rate_y_at_stop_rad_s"] = float(h["swing_rate_y"][first])
    found.update({k: v for k, v in extremes.items() if k in SPATIAL_EXTREMES and v is not None})
    out: dict[str, Any] = {"max_abs_swing_angle_y_rad": found["max_abs_swing_angle_y_rad"]}
    out["residual_swing_amplitude_y_rad"] = None
    if stop_time is not None:
        out["residual_swing_amplitude_y_rad"] = free_swing_amplitude(
            found["swing_angle_y_at_stop_rad"],
            found["swing_rate_y_at_stop_rad_s"],
            swing_length(scenario, stop_time),  # the hoist's l at the stop, as for θx
            scenario.simulation.gravity,
            extremes.get("trolley_deflection_rate_at_stop_m_s") or 0.0,  # Ẇ, as for θx
        )
        out["swing_angle_y_at_stop_rad"] = found["swing_angle_y_at_stop_rad"]
        out["swing_rate_y_at_stop_rad_s"] = found["swing_rate_y_at_stop_rad_s"]
    accel = found["max_abs_bridge_acceleration_m_s2"]
    moving = girder_mass(scenario) + scenario.trolley.mass + scenario.payload.mass
    out["max_abs_bridge_acceleration_m_s2"] = accel
    out["max_bridge_drive_force_N"] = found["max_bridge_drive_force_N"]
    out["phi5_bridge_simulated"] = (
        found["max_bridge_drive_force_N"] / (moving * accel) if accel > 0 else None
    )
    for key in ("max_lateral_midspan_deflection_m", "max_lateral_midspan_moment_Nm"):
        out[key] = found[key] if scenario.simulation.lateral_modes else None
    return out


#: summary keys of the state at the trolley's stop (the first grid point at or after it): swing
#: angle, swing rate, and the girder's vertical speed under the trolley; the residual swing
#: amplitude is computed from them. None when the trolley does not stop within the run.
STOP_STATE = (
    "swing_angle_at_stop_rad",
    "swing_rate_at_stop_rad_s",
    "trolley_deflection_rate_at_stop_m_s",
)

#: design quantities of the summary the integrators take over every step: the corrected
#: midspan moment (:func:`cranedyn.model.design.corrected_moment`) and the trolley's range
DESIGN_EXTREMES = (
    "max_midspan_moment_corrected_Nm",
    "min_trolley_position_m",
    "max_trolley_position_m",
)

#: summary keys that the integrators take over every step (``Result.extremes``), so that they
#: stay exact when the stored time histories are decimated (``simulation.output_every``)
STEP_EXTREMES = (
    "max_midspan_deflection_m",
    "time_of_max_midspan_deflection_s",
    "max_abs_swing_angle_rad",
    "max_abs_swing_after_stop_rad",
    "max_abs_trolley_acceleration_m_s2",
    "max_wheel_load_N",
    "min_wheel_load_N",
    "max_rope_tension_N",
    "max_trolley_deflection_m",
    "max_midspan_moment_Nm",
    *STOP_STATE,
    *DESIGN_EXTREMES,
    # appended after the design extremes, so that the kernel's indices of the others stay
    "min_rope_tension_N",
    "max_drive_force_N",
)

#: name -> (unit, long name) of the histories at the girder sections, shape (time, section)
SECTION_VARIABLES: dict[str, tuple[str, str]] = {
    "section_moment": (
        "N m",
        "bending moment at the section, with the static correction of the truncated modes "
        "(sagging positive)",
    ),
    "section_stress": ("Pa", "bending stress M / W at the section (tension positive)"),
    "section_deflection": ("m", "girder deflection at the section (downward positive)"),
}


#: unit and long name of the corrected midspan moment in files
#: (:meth:`Result.midspan_moment_corrected`)
CORRECTED_MOMENT = (
    "N m",
    "bending moment at midspan with the static correction of the truncated modes (sagging "
    "positive)",
)


def stop_threshold(stop_time: float, duration: float) -> float:
    """Grid points at or after this time (s) count as "after the stop" at ``stop_time`` (s):
    a round-off below it, so that the grid point on the stop itself is included."""
    return stop_time - 1e-9 * max(1.0, duration)


def run_summary(stats: dict[str, Any]) -> dict[str, Any]:
    """The summary keys that describe the integration rather than the crane: ``dt_s``, the
    step (s), and ``estimated_error``, the estimated relative error of the max midspan
    deflection and the residual swing amplitude (and of φ2, φ3 in a lift-off or release run;
    :data:`cranedyn.solve.accuracy.CONTROLLED`) (None unless simulation.tolerance or
    simulation.error_estimate asked for it)."""
    dt = stats.get("dt")
    return {
        "dt_s": None if dt is None else float(dt),
        "estimated_error": stats.get("estimated_error"),
    }


#: summary keys that :func:`_history_summary` takes from the time histories (the state at the
#: stop and what follows it aside)
_FROM_HISTORIES = tuple(
    key
    for key in STEP_EXTREMES
    if key not in (*STOP_STATE, *DESIGN_EXTREMES, "max_abs_swing_after_stop_rad")
    # with the dynamic factors (cranedyn.model.lifting), which take it from the histories
    and key != "max_drive_force_N"
)


#: the order of the run's keys in the summary (``residual_swing_amplitude_rad`` comes from the
#: state at the stop)
_SUMMARY_ORDER = (
    *_FROM_HISTORIES[:3],
    "residual_swing_amplitude_rad",
    "max_abs_swing_after_stop_rad",
    *STOP_STATE,
    *(k for k in _FROM_HISTORIES[3:] if k != "min_rope_tension_N"),
)
# the minimum rope tension beside the maximum
_SUMMARY_ORDER = (
    *_SUMMARY_ORDER[: _SUMMARY_ORDER.index("max_rope_tension_N") + 1],
    "min_rope_tension_N",
    *_SUMMARY_ORDER[_SUMMARY_ORDER.index("max_rope_tension_N") + 1 :],
)


def _history_summary(h: dict[str, np.ndarray], t: np.ndarray, stop_time: float | None):
    """The extremes of the summary from time histories ``h`` at times ``t`` (s), and the state
    at the first row at or after ``stop_time`` (s; None: the trolley does not stop in the run).
    """
    w = h["midspan_deflection"]
    k = int(np.argmax(w))
    theta = np.abs(h["swing_angle"])
    out = {
        "max_midspan_deflection_m": float(w[k]),
        "time_of_max_midspan_deflection_s": float(t[k]),
        "max_abs_swing_angle_rad": float(theta.max()),
        "max_abs_trolley_acceleration_m_s2": float(np.abs(h["trolley_acceleration"]).max()),
        "max_wheel_load_N": float(h["wheel_load"].max()),
        "min_wheel_load_N": float(h["wheel_load"].min()),
        "max_rope_tension_N": float(h["rope_tension"].max()),
        "min_rope_tension_N": float(h["rope_tension"].min()),
        "max_trolley_deflection_m": float(h["trolley_deflection"].max()),
        "max_midspan_moment_Nm": float(h["midspan_moment"].max()),
    }
    if stop_time is not None:
        after = t >= stop_threshold(stop_time, float(t[-1]))
        first = int(np.argmax(after))
        # The stored row at the stop; the integrators record the state there (with the
        # girder's speed, which no history holds) in ``extremes``, which override these.
        out["max_abs_swing_after_stop_rad"] = float(theta[after].max())
        out["swing_angle_at_stop_rad"] = float(h["swing_angle"][first])
        out["swing_rate_at_stop_rad_s"] = float(h["swing_rate"][first])
        out["trolley_deflection_rate_at_stop_m_s"] = 0.0
    return out


# The process's umask, read once at import (reading it means setting it, which is not
# thread-safe): files written through a private temporary file get the usual mode from it.
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def atomic_write(
    path: str | Path, write: Callable[[Path], None], keep_suffix: bool = False
) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it into place.

    A crash or an exception never leaves a half-written ``path`` behind. A path that cannot
    be written raises :class:`~cranedyn.errors.OutputError` with a one-line message. With
    ``keep_suffix`` the temporary name ends in ``path``'s suffix too (``.x.gif.abc.tmp.gif``),
    for writers that pick the format from the extension.
    """
    from .errors import OutputError

    path = Path(path)
    if path.is_dir():
        raise OutputError(f"cannot write '{path}': it is a directory; give a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        suffix = ".tmp" + (path.suffix if keep_suffix else "")
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    except OSError as exc:
        where = f" ('{exc.filename}')" if exc.filename and str(exc.filename) != str(path) else ""
        raise OutputError(f"cannot write '{path}': {exc.strerror or exc}{where}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        # mkstemp creates the file readable by its owner only; results are meant to be shared
        os.chmod(tmp_path, 0o666 & ~_UMASK)
        os.replace(tmp_path, path)
    except BaseException as exc:
        tmp_path.unlink(missing_ok=True)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(f"cannot write '{path}': {exc.strerror or exc}") from None
        raise
    return path


@dataclass
class Result:
    """Time histories of one run, and the inputs that produced them.

    Attributes
    ----------
    scenario : Scenario
        The validated input.
    time : ndarray, shape (n,)
        Output times (s).
    modal_coordinates : ndarray, shape (n, N)
        Girder modal coordinates q_i (m).
    histories : dict of str to ndarray, shape (n,)
        Every variable of :data:`VARIABLES`.
    stop_time : float or None
        Time (s) from which the trolley rests; None if it never stops.
    stats : dict
        Solver statistics: steps, Newton iterations, integrator name.
    extremes : dict
        Summary values taken over every integration step (they may differ from the output
        arrays when output is decimated); filled by the integrator.
    """

    scenario: Any
    time: np.ndarray
    modal_coordinates: np.ndarray
    histories: dict[str, np.ndarray]
    stop_time: float | None
    stats: dict[str, Any] = field(default_factory=dict)
    extremes: dict[str, Any] = field(default_factory=dict)

    def __setattr__(self, name: str, value: Any) -> None:
        # Replacing any of the run's data makes a cached summary and section histories stale.
        self.__dict__.pop("_summary", None)
        self.__dict__.pop("_summary_values", None)
        self.__dict__.pop("_sections", None)
        self.__dict__.pop("_warnings", None)
        object.__setattr__(self, name, value)

    def __getitem__(self, name: str) -> np.ndarray:
        if name in SECTION_VARIABLES and name not in self.histories:
            return self.section_histories()[name]
        return self.histories[name]

    def __getattr__(self, name: str) -> np.ndarray:
        histories = self.__dict__.get("histories", {})
        if name in histories:
            return histories[name]
        if name in SECTION_VARIABLES and "scenario" in self.__dict__:
            found = self.section_histories()
            if name in found:
                return found[name]
        raise AttributeError(name)

    def midspan_moment_corrected(self) -> np.ndarray:
        """Midspan bending moment (N m, sagging positive) with the static correction of the
        truncated modes, at every kept row, shape (n,): the moment whose maximum is the
        summary's ``max_midspan_moment_corrected_Nm`` (``midspan_moment`` is the modal sum
        alone, about 4/(π² N) low under a point load near midspan)."""
        from .model.design import corrected_moment
        from .model.girder import ModalGirder

        girder = ModalGirder.from_scenario(self.scenario)
        h = self.histories
        return corrected_moment(
            girder,
            self.modal_coordinates,
            girder.length / 2,
            h["wheel_load"],
            h["trolley_position"],
        )

    # -- girder sections ------------------------------------------------------------------
    @property
    def sections(self) -> np.ndarray:
        """The sections x (m) of :meth:`section_histories`: ``outputs.sections`` or midspan."""
        return np.asarray(self.scenario.sections, dtype=float)

    def section_histories(self) -> dict[str, np.ndarray]:
        """``section_moment`` (N m), ``section_stress`` (Pa, only with a section modulus) and
        ``section_deflection`` (m) at :attr:`sections`, each shape (time, section).

        The moment has the static correction of the truncated modes; moment and deflection
        include the girder's self weight when ``girder.include_self_weight`` is set. Computed
        once per Result from the kept rows.
        """
        cached = self.__dict__.get("_sections")
        if cached is None:
            from .model.design import section_histories

            cached = self.__dict__["_sections"] = section_histories(self)
        return dict(cached)

    # -- summary --------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """Key numbers of the run (SI units, JSON-serialisable).

        ``residual_swing_amplitude_rad`` is the amplitude of the free swing after the trolley
        has stopped, from the state at the stop
        (:func:`~cranedyn.motion.swing.free_swing_amplitude`), whatever the duration;
        ``max_abs_swing_after_stop_rad`` is the largest |θ| seen after the stop within the
        duration. Both are None if the trolley does not stop within the duration. Computed
        once per Result (a Result is not changed after the run); each call returns a fresh
        copy.
        """
        cached = self.__dict__.get("_summary")
        if cached is None:
            from .model.checks import run_warnings

            out = self.summary_without_warnings()
            found = run_warnings(self.scenario, out)
            self.__dict__["_warnings"] = found
            out["warnings"] = [w.code for w in found]
            cached = self.__dict__["_summary"] = out
        return dict(cached)

    def summary_without_warnings(self) -> dict[str, Any]:
        """:meth:`summary` but its last key, ``warnings``: the same keys in the same order,
        the same values. Where only the numbers are read (a sweep stores no warning codes,
        the finiteness check reads only floats) the warnings are not worked out. Computed
        once per Result; each call returns a fresh copy."""
        cached = self.__dict__.get("_summary_values")
        if cached is None:
            cached = self.__dict__["_summary_values"] = self._compute_summary()
        return dict(cached)

    def _compute_summary(self) -> dict[str, Any]:
        h, t = self.histories, self.time
        duration = float(t[-1])
        stops = self.stop_time is not None and self.stop_time <= duration
        # The integrators take the extremes over every step (``extremes``); the kept rows
        # give only what they did not (a Result built by hand, or read from an old file).
        missing = any(key not in self.extremes for key in _FROM_HISTORIES)
        found = _history_summary(h, t, self.stop_time if stops else None) if missing else {}
        out = {
            "model": self.scenario.simulation.model,
            "modes": self.scenario.simulation.modes,
            "duration_s": duration,
            **{key: found.get(key) for key in _SUMMARY_ORDER},
            "trolley_stop_time_s": self.stop_time,
        }
        from .model.lifting import lifting_summary  # phi2, phi3, phi5 (needs the scenario)

        out.update(lifting_summary(self, {**found, **self.extremes}))
        out.update(self.extremes)
        if stops:
            out["residual_swing_amplitude_rad"] = free_swing_amplitude(
                out["swing_angle_at_stop_rad"],
                out["swing_rate_at_stop_rad_s"],
                swing_length(self.scenario, self.stop_time),  # the hoist's l at the stop
                self.scenario.simulation.gravity,
                out["trolley_deflection_rate_at_stop_m_s"],
            )
        if is_spatial(self.scenario):
            out.update(
                spatial_summary(
                    self.scenario, h, t, self.stop_time if stops else None, self.extremes
                )
            )
        from .model.design import (
            design_summary,  # DAF, stress, deflection limit (needs the scenario)
        )

        out.update(design_summary(self, out))
        if is_spatial(self.scenario):
            from .model.lateral import lateral_design_summary  # W_z (needs the scenario)

            out.update(lateral_design_summary(self, out))
        from .model.fatigue import fatigue_summary

        out.update(fatigue_summary(self))
        out["steps"] = int(self.stats.get("steps", len(t) - 1))
        out.update(run_summary(self.stats))
        return out

    @property
    def warnings(self) -> list:
        """The run's warnings (:class:`cranedyn.model.checks.RunWarning`: ``code`` and a
        one-line ``message``): lift-off, a slack rope, a time step too coarse for the swing or
        the girder modes at ``simulation.accuracy``, the deflection limit exceeded. Their
        codes are the summary's ``warnings``."""
        self.summary()
        return list(self.__dict__["_warnings"])

    # -- conversion and output ------------------------------------------------------------
    def to_xarray(self):
        """The run as an :class:`xarray.Dataset` with ``units`` and ``long_name`` attributes.

        Dimensions: ``time`` (s), ``mode`` (1..N) and ``section`` (m, the positions of the
        section histories). The scenario and the summary are stored as JSON in the attributes
        ``scenario`` and ``summary``.
        """
        import xarray as xr

        n_modes = self.modal_coordinates.shape[1]
        data_vars = {
            name: ("time", self.histories[name], {"units": unit, "long_name": long})
            for name, (unit, long) in self._variables().items()
        }
        unit, long = CORRECTED_MOMENT
        data_vars["midspan_moment_corrected"] = (
            "time",
            self.midspan_moment_corrected(),
            {"units": unit, "long_name": long},
        )
        for name, values in self.section_histories().items():
            unit, long = SECTION_VARIABLES[name]
            data_vars[name] = (("time", "section"), values, {"units": unit, "long_name": long})
        data_vars["modal_coordinates"] = (
            ("time", "mode"),
            self.modal_coordinates,
            {"units": "m", "long_name": "girder modal coordinate q_i"},
        )
        summary = self.summary()
        ds = xr.Dataset(
            data_vars,
            coords={
                "time": ("time", self.time, {"units": "s", "long_name": "time"}),
                "mode": ("mode", np.arange(1, n_modes + 1), {"long_name": "mode number i"}),
                "section": (
                    "section",
                    self.sections,
                    {"units": "m", "long_name": "girder section x from the left support"},
                ),
            },
            attrs={
                "title": self.scenario.title or "cranedyn simulation",
                "model": self.scenario.simulation.model,
                "scenario": json.dumps(self.scenario.to_dict()),
                "summary": json.dumps(summary),
                "stop_time": -1.0 if self.stop_time is None else float(self.stop_time),
                "Conventions": "CF-1.8",
                "source": "cranedyn",
            },
        )
        return ds

    def _variables(self) -> dict[str, tuple[str, str]]:
        """The time histories this Result writes: :data:`VARIABLES`, and the
        :data:`SPATIAL_VARIABLES` it carries."""
        extra = {k: v for k, v in SPATIAL_VARIABLES.items() if k in self.histories}
        return {**VARIABLES, **extra}

    def to_netcdf(self, path: str | Path) -> Path:
        """Write the Dataset to a netCDF file, atomically. Returns the path."""
        ds = self.to_xarray()
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))

    def to_csv(self, path: str | Path) -> Path:
        """Write the time histories as CSV (one column per variable, units in the header)."""
        variables = self._variables()
        names = list(variables)
        header = ["time_s"] + [
            f"{n}_{variables[n][0].replace('/', '_per_').replace(' ', '')}" for n in names
        ]
        header.append("midspan_moment_corrected_Nm")
        table = np.column_stack(
            [self.time] + [self.histories[n] for n in names] + [self.midspan_moment_corrected()]
        )

        def write(tmp: Path) -> None:
            np.savetxt(tmp, table, delimiter=",", header=",".join(header), comments="", fmt="%.10g")

        return atomic_write(path, write)

    @classmethod
    def from_xarray(cls, ds) -> Result:
        """Rebuild a Result from :meth:`to_xarray` output (e.g. a saved netCDF file)."""
        from .model.lifting import LIFTING_KEYS
        from .scenario import load_stored_scenario

        scenario = load_stored_scenario(json.loads(ds.attrs["scenario"]))
        stop = float(ds.attrs.get("stop_time", -1.0))
        summary = json.loads(ds.attrs.get("summary", "{}"))
        return cls(
            scenario=scenario,
            time=ds["time"].values,
            modal_coordinates=ds["modal_coordinates"].values,
            # files written before a variable existed lack it: NaN, not a crash; a planar
            # run's file has no spatial variables
            histories={
                **{
                    name: ds[name].values if name in ds else np.full(ds.sizes["time"], np.nan)
                    for name in VARIABLES
                },
                **{name: ds[name].values for name in SPATIAL_VARIABLES if name in ds},
            },
            stop_time=None if stop < 0 else stop,
            stats={
                "steps": summary.get("steps"),
                "dt": summary.get("dt_s"),
                "estimated_error": summary.get("estimated_error"),
            },
            # Extremes over every step survive a decimated file.
            extremes={
                **{key: summary[key] for key in (*STEP_EXTREMES, *LIFTING_KEYS) if key in summary},
                **{k: summary[k] for k in SPATIAL_EXTREMES if summary.get(k) is not None},
            },
        )


def open_result(path: str | Path) -> Result:
    """Read a Result written by :meth:`Result.to_netcdf`."""
    import xarray as xr

    from .errors import ScenarioError

    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"results: file '{path}' not found")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return Result.from_xarray(ds.load())
    except (OSError, KeyError, ValueError) as exc:
        raise ScenarioError(f"results: '{path}' is not a cranedyn netCDF file ({exc})") from None
