"""Exceptions raised by cranedyn.

Every error a user can cause carries a single-line message that names the offending field,
the bad value, what is allowed and the unit, so the CLI can print it verbatim.
"""

from __future__ import annotations

import difflib
import functools
import math
from collections.abc import Callable, Iterable
from typing import Any


class CranedynError(Exception):
    """Base class of every error cranedyn raises on purpose."""


class ScenarioError(CranedynError, ValueError):
    """The scenario (file, dictionary or table) is invalid.

    Attributes
    ----------
    problems : list of str
        Every problem found, each a full one-line message; the message of the exception is
        the first of them, followed by the keys of the others.
    keys : list of str
        The dotted key each problem is about (``""`` where a problem names no single key).
    """

    def __init__(self, message: str, problems: Iterable[str] | None = None, keys=None):
        super().__init__(message)
        self.problems = list(problems) if problems else [message]
        self.keys = list(keys) if keys else [""] * len(self.problems)

    def __reduce__(self):
        # Keep every problem across pickling (dask sends errors between processes).
        return (type(self), (str(self), self.problems, self.keys))

    @classmethod
    def of(cls, problems: list[tuple[str, str]], listed: int = 3) -> ScenarioError:
        """One error for several ``(key, message)`` problems: the first in full, then
        ``(and 6 more: girder.youngs_modulus, girder.density, …)`` naming up to ``listed``
        keys of the others."""
        keys = [k for k, _ in problems]
        messages = [" ".join(m.split()) for _, m in problems]
        line = messages[0]
        rest = [k or "(no key)" for k in keys[1:]]
        if rest:
            names = ", ".join(rest[:listed]) + (", …" if len(rest) > listed else "")
            line += f" (and {len(rest)} more: {names})"
        return cls(line, messages, keys)


class OutputError(CranedynError, OSError):
    """A result file cannot be written (bad path, no permission, disk full)."""


class SimulationError(CranedynError, RuntimeError):
    """The time integration failed (divergence or Newton non-convergence).

    Attributes
    ----------
    time : float
        Simulated time (s) at which the failure happened.
    """

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time


def did_you_mean(word: str, choices: Iterable[str], cutoff: float = 0.6) -> str:
    """``"; did you mean 'choice'?"`` naming the choice closest to ``word``, or ``""`` when
    none is as close as ``cutoff`` (difflib's similarity ratio, 0-1)."""
    guess = difflib.get_close_matches(word, list(choices), n=1, cutoff=cutoff)
    return f"; did you mean '{guess[0]}'?" if guess else ""


_MAGNITUDES = "check the scenario for values far outside physical ranges"


def not_finite(time: float, what: str) -> SimulationError:
    """The error of a solution that stops being finite at ``time`` (s), in ``what``."""
    return SimulationError(
        f"the solution is not finite from t = {time:.6g} s on ({what}); {_MAGNITUDES}, "
        "or reduce simulation.dt",
        time,
    )


def numerical_failures_as_errors(run: Callable[..., Any]) -> Callable[..., Any]:
    """Decorate a function that returns a Result so that numerical breakdown is a SimulationError.

    Inside ``run``, numpy's overflow, invalid and divide warnings are silenced: a value that
    leaves double precision becomes inf or nan, which the integrators' finiteness checks
    report with the time it happened, and the returned Result is checked to be finite
    everywhere. Singular systems and Python-level overflow also become a SimulationError, so a
    user never sees a traceback for an absurd but well-formed scenario.
    """

    @functools.wraps(run)
    def guarded(*args: Any, **kwargs: Any) -> Any:
        import numpy as np

        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                result = run(*args, **kwargs)
        except (ArithmeticError, np.linalg.LinAlgError) as exc:
            text = exc.args[-1] if exc.args and isinstance(exc.args[-1], str) else str(exc)
            message = " ".join(text.split()) or type(exc).__name__
            raise SimulationError(
                f"the run broke down numerically ({message}); {_MAGNITUDES}", float("nan")
            ) from None
        # A kernel run checked every output at every step already ("finite_checked").
        checked = getattr(result, "stats", {}).get("finite_checked", False)
        histories = {} if checked else dict(getattr(result, "histories", {}))
        if not checked and getattr(result, "modal_coordinates", None) is not None:
            histories["modal_coordinates"] = result.modal_coordinates
        first, worst = None, None
        for name, values in histories.items():
            values = np.asarray(values, dtype=float).reshape(len(values), -1)
            with np.errstate(over="ignore", invalid="ignore"):
                if np.isfinite(values.sum()):
                    # One pass: a nan or inf anywhere makes the sum non-finite. (A sum that
                    # overflows from finite values is located row by row below and passes.)
                    continue
            bad = ~np.isfinite(values).all(axis=1)
            if bad.any() and (first is None or int(np.argmax(bad)) < first):
                first, worst = int(np.argmax(bad)), name
        if first is not None:
            raise not_finite(float(result.time[first]), worst)
        # Finite histories can still overflow in derived numbers (moments, stresses); find
        # out now rather than when the summary is printed.
        if hasattr(result, "summary"):
            # Only the floats are checked: a Result's summary without its warnings is enough.
            numbers = getattr(result, "summary_without_warnings", result.summary)
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                summary = numbers()
            for key, value in summary.items():
                if isinstance(value, float) and not math.isfinite(value):
                    raise SimulationError(
                        f"the summary value {key} = {value} is not finite; {_MAGNITUDES}",
                        float("nan"),
                    )
        return result

    return guarded
