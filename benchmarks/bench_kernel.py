"""Speed of the compiled kernel: every ratio measured in this one process.

    python benchmarks/bench_kernel.py            # everything (about 5 minutes on 2 cores)
    python benchmarks/bench_kernel.py --json     # the numbers as one JSON object at the end
    python benchmarks/bench_kernel.py --quick    # fewer repeats, shorter scipy runs

The scenario is the representative QD-300t/31m crane (examples/qd300t31m.toml, assumed
parameters): pendulum model, N = 10, dt = 1 ms, the full 69.8 s move. Sections:

1. kernel vs the reference integrator (cranedyn.solve.reference, NumPy/LAPACK per step);
2. kernel vs a dense compiled Newmark-Newton step (benchmarks/dense_newmark.py: numba,
   np.linalg.solve of the full tangent each iteration, O(N³));
3. kernel vs scipy solve_ivp (DOP853 and Radau, rtol = 1e-9) at equal accuracy, on the first
   second of the move (the acceleration jump excites every mode): the accuracy of each is its
   largest error in midspan deflection and swing angle, relative to their largest values,
   against a Richardson-extrapolated kernel solution (dt = 6.25 us and 3.125 us). Both ways:
   the kernel's step halved from 1 ms until it is as accurate as solve_ivp at rtol 1e-9, and
   solve_ivp's rtol loosened from 1e-9 while it is still as accurate as the kernel at 1 ms;
4. kernel time vs N = 5, 10, 20, 40, 80 (and the dense step's, for contrast);
5. cold-start costs: ``cranedyn --help``, a second ``cranedyn run`` (numba cache), and the
   peak memory of a 1-hour run with decimated output.

Times are the best of several warm runs (time.perf_counter), so they measure the code, not
the neighbours on a shared machine; the process CPU time is printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from dense_newmark import run_dense  # noqa: E402

import cranedyn  # noqa: E402
from cranedyn.solve import kernel as kernels  # noqa: E402
from cranedyn.solve import reference as newmark  # noqa: E402
from cranedyn.solve import simulate as runner  # noqa: E402

EXAMPLE = HERE.parent / "examples" / "qd300t31m.toml"
RESULTS: dict = {}


def timed(fn, repeats: int) -> tuple[float, float]:
    """Best wall time and best CPU time (s) of ``repeats`` calls."""
    wall, cpu = np.inf, np.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def show(label: str, wall: float, cpu: float | None = None, extra: str = "") -> None:
    cpu_text = f"  (cpu {cpu * 1e3:9.2f} ms)" if cpu is not None else ""
    print(f"  {label:<46} {wall * 1e3:10.2f} ms{cpu_text} {extra}")


def machine() -> dict:
    model = platform.processor()
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = next(
            line.split(":", 1)[1].strip() for line in out.splitlines() if "Model name" in line
        )
    except (OSError, StopIteration):
        pass
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": __import__("numba").__version__,
        "scipy": __import__("scipy").__version__,
        "load_average_1min": os.getloadavg()[0],
    }


# -- 1 and 2 ----------------------------------------------------------------------------------
def section_reference_and_dense(scenario, repeats: int) -> None:
    print("\n1-2. QD-300t/31m, pendulum, N = 10, dt = 1 ms, full move")
    model, drive, u0, v0, settings, motion = runner.prepare(scenario)
    steps = drive.n_steps
    cranedyn.simulate(scenario)  # compile or load the kernel
    run_dense(model, drive, u0, v0, settings)  # compile or load the dense step

    wall, cpu = timed(lambda: cranedyn.simulate(scenario), repeats)
    show("cranedyn.simulate (kernel, incl. summary check)", wall, cpu)
    RESULTS["simulate_ms"] = wall * 1e3
    wall, cpu = timed(lambda: runner._simulate_streamed(scenario, None), repeats)
    show("kernel path: scenario -> Result", wall, cpu, f"{wall / steps * 1e6:.2f} us/step")
    RESULTS["kernel_path_ms"] = wall * 1e3
    RESULTS["kernel_path_us_per_step"] = wall / steps * 1e6
    wall_k, cpu_k = timed(lambda: kernels.integrate(model, drive, u0, v0, settings), repeats)
    show("kernel integration only (pre-sampled drive)", wall_k, cpu_k)
    RESULTS["kernel_integrate_ms"] = wall_k * 1e3
    wall, cpu = timed(
        lambda: newmark.Drive.sample(motion, drive.t, scenario.girder.length), repeats
    )
    show("  of which Drive.sample would be", wall, cpu)
    RESULTS["drive_sample_ms"] = wall * 1e3

    # The reference costs ~0.4 ms per step: time 3 s of the move and scale per step.
    short = scenario.replace({"simulation.duration": 3.0})
    s_model, s_drive, s_u0, s_v0, s_settings, _ = runner.prepare(short)
    wall_r, cpu_r = timed(lambda: newmark.integrate(s_model, s_drive, s_u0, s_v0, s_settings), 1)
    per_step_ref = wall_r / s_drive.n_steps
    wall_ks, _ = timed(lambda: kernels.integrate(s_model, s_drive, s_u0, s_v0, s_settings), repeats)
    per_step_kernel = wall_ks / s_drive.n_steps
    show("reference integration, first 3 s", wall_r, cpu_r, f"{per_step_ref * 1e6:.1f} us/step")
    show("kernel integration, first 3 s", wall_ks)
    ratio_ref = per_step_ref / per_step_kernel
    print(f"  -> kernel is {ratio_ref:,.0f}x faster than the reference (per step, same steps)")
    RESULTS["reference_us_per_step"] = per_step_ref * 1e6
    RESULTS["speedup_vs_reference"] = ratio_ref

    wall_d, cpu_d = timed(lambda: run_dense(model, drive, u0, v0, settings), max(1, repeats // 3))
    show("dense compiled Newmark-Newton, full move", wall_d, cpu_d)
    dense_u = run_dense(model, drive, u0, v0, settings)
    kernel_u = kernels.integrate(model, drive, u0, v0, settings).u
    agree = float(np.max(np.abs(dense_u - kernel_u)) / np.max(np.abs(kernel_u)))
    print(
        f"  -> kernel is {wall_d / wall_k:.1f}x faster than the dense step "
        f"(same answer to {agree:.1e})"
    )
    RESULTS["dense_ms"] = wall_d * 1e3
    RESULTS["speedup_vs_dense"] = wall_d / wall_k


# -- 3 -------------------------------------------------------------------------------------------
def ivp_problem(scenario):
    """Right-hand side of the pendulum model as a first-order system, for solve_ivp."""
    model, drive, u0, v0, settings, motion = runner.prepare(scenario)
    dof = model.n_dof
    span = scenario.girder.length

    def rhs(t, y, lo):
        # At the start of a segment take the motion's right limit (breakpoints are segment ends).
        k = motion.evaluate(t, side=+1 if t <= lo else -1)
        x = float(k.x)
        point = model.load_point(x, float(k.v), float(k.a), 0.0 < x < span)
        u, vel = y[:dof], y[dof:]
        return np.concatenate([vel, newmark.initial_acceleration(model, u, vel, point)])

    return model, motion, np.concatenate([u0, v0]), rhs


def solve_with_ivp(scenario, method: str, rtol: float, t_eval: np.ndarray):
    from scipy.integrate import solve_ivp

    model, motion, y, rhs = ivp_problem(scenario)
    duration = float(t_eval[-1])
    edges = np.unique(np.concatenate([[0.0, duration], motion.breakpoints]))
    edges = edges[edges <= duration]
    pieces, nfev = [], 0
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        inside = t_eval[(t_eval >= lo) & (t_eval <= hi)]
        # atol = 1e-3 rtol: the states are O(1e-2) m and rad, so neither tolerance dominates.
        sol = solve_ivp(rhs, (lo, hi), y, method=method, rtol=rtol, atol=1e-3 * rtol, args=(lo,),
                        dense_output=True)  # fmt: skip
        if not sol.success:
            raise RuntimeError(sol.message)
        nfev += sol.nfev
        pieces.append((inside, sol.sol(inside)))
        y = sol.y[:, -1]
    times = np.concatenate([p[0] for p in pieces])
    states = np.concatenate([p[1] for p in pieces], axis=1)
    _, keep = np.unique(times, return_index=True)
    q = states[: model.N, keep].T
    theta = states[model.N, keep]
    return q @ np.sin(model.girder.wavenumbers * scenario.girder.length / 2), theta, nfev


def kernel_on(scenario, dt: float, t_eval: np.ndarray, newton_tol: float | None = None):
    changes = {"simulation.dt": dt}
    if newton_tol is not None:
        changes["simulation.newton_tol"] = newton_tol
    r = cranedyn.simulate(scenario.replace(changes))
    idx = np.searchsorted(r.time, t_eval)
    assert np.allclose(r.time[idx], t_eval, rtol=0, atol=1e-12)
    return r.midspan_deflection[idx], r.swing_angle[idx]


def section_solve_ivp(scenario, quick: bool) -> None:
    duration = 0.5 if quick else 1.0
    print(f"\n3. solve_ivp at equal accuracy, first {duration:g} s of the move")
    short = scenario.replace({"simulation.duration": duration})
    t_eval = np.linspace(0.0, duration, int(round(duration / 0.01)) + 1)
    # Truth: Richardson extrapolation of the second-order kernel on nested grids, fine enough
    # (ω_N dt <= 0.04) for the dt² term to dominate; Newton converged to 1e-13.
    w1, th1 = kernel_on(short, 6.25e-6, t_eval, newton_tol=1e-13)
    w2, th2 = kernel_on(short, 3.125e-6, t_eval, newton_tol=1e-13)
    w_true, th_true = (4 * w2 - w1) / 3, (4 * th2 - th1) / 3
    w0, th0 = kernel_on(short, 1.25e-5, t_eval, newton_tol=1e-13)
    w_coarse, th_coarse = (4 * w1 - w0) / 3, (4 * th1 - th0) / 3

    def error(w, th):
        return max(
            np.max(np.abs(w - w_true)) / np.max(np.abs(w_true)),
            np.max(np.abs(th - th_true)) / np.max(np.abs(th_true)),
        )

    print(
        "  error = max relative error of midspan deflection and swing angle (every 10 ms) vs a\n"
        "  Richardson-extrapolated kernel run (dt = 6.25 and 3.125 us); its change from the\n"
        f"  next coarser pair is {error(w_coarse, th_coarse):.1e}"
    )
    RESULTS["ivp_run_s"] = duration
    default = short.replace({"simulation.dt": 1e-3})
    wall_1ms, _ = timed(lambda: runner._simulate_streamed(default, None), 7)
    err_1ms = error(*kernel_on(short, 1e-3, t_eval))
    show("kernel, dt = 1 ms (the default)", wall_1ms, None, f"error {err_1ms:.1e}")
    for method in ("DOP853", "Radau"):
        t0 = time.perf_counter()
        w, th, nfev = solve_with_ivp(short, method, 1e-9, t_eval)
        wall_ivp = time.perf_counter() - t0
        err_ivp = error(w, th)
        # The kernel made as accurate as solve_ivp at rtol 1e-9: halve dt until it is.
        dt = 1e-3
        while True:
            wk, thk = kernel_on(short, dt, t_eval)
            if error(wk, thk) <= err_ivp or dt < 2e-6:
                break
            dt /= 2
        run = short.replace({"simulation.dt": dt})
        wall_k, _ = timed(lambda run=run: runner._simulate_streamed(run, None), 5)
        err_k = error(wk, thk)
        show(f"solve_ivp {method} rtol 1e-9 ({nfev} f-evals)", wall_ivp, None,
             f"error {err_ivp:.1e}")  # fmt: skip
        show(f"kernel, dt = {dt * 1e3:g} ms", wall_k, None, f"error {err_k:.1e}")
        print(
            f"  -> kernel is {wall_ivp / wall_k:,.0f}x faster than {method} at rtol 1e-9's accuracy"
        )
        print(f"  -> at dt = 1 ms it is {wall_ivp / wall_1ms:,.0f}x faster (error {err_1ms:.0e})")
        # solve_ivp made only as accurate as the kernel at 1 ms: loosen rtol while it still is.
        rtol, loose = 1e-9, (wall_ivp, err_ivp, 1e-9)
        while rtol < 1e-3:
            rtol *= 10
            t0 = time.perf_counter()
            w, th, _ = solve_with_ivp(short, method, rtol, t_eval)
            wall_loose = time.perf_counter() - t0
            if error(w, th) > err_1ms:
                break
            loose = (wall_loose, error(w, th), rtol)
        show(f"solve_ivp {method} rtol {loose[2]:.0e}", loose[0], None, f"error {loose[1]:.1e}")
        print(
            f"  -> at the kernel's 1 ms accuracy the kernel is {loose[0] / wall_1ms:,.0f}x faster"
        )
        RESULTS[f"ivp_{method}"] = {
            "ivp_s": wall_ivp,
            "ivp_error": err_ivp,
            "nfev": nfev,
            "kernel_dt_s": dt,
            "kernel_ms": wall_k * 1e3,
            "kernel_error": err_k,
            "kernel_error_at_1ms": err_1ms,
            "kernel_ms_at_1ms": wall_1ms * 1e3,
            "speedup": wall_ivp / wall_k,
            "speedup_at_1ms": wall_ivp / wall_1ms,
            "loose_rtol": loose[2],
            "loose_ivp_s": loose[0],
            "loose_error": loose[1],
            "speedup_at_kernel_accuracy": loose[0] / wall_1ms,
        }


# -- 4 -------------------------------------------------------------------------------------------
def section_modes(scenario, repeats: int) -> None:
    print("\n4. time vs N (full move, dt = 1 ms)")
    base = None
    RESULTS["modes"] = {}
    for n in (5, 10, 20, 40, 80):
        s = scenario.replace({"simulation.modes": n})
        args = runner.prepare(s)[:5]
        kernels.integrate(*args)
        wall, _ = timed(lambda args=args: kernels.integrate(*args), repeats)
        wall_path, _ = timed(lambda s=s: runner._simulate_streamed(s, None), repeats)
        wall_d, _ = timed(lambda args=args: run_dense(*args), 1)
        base = wall if n == 10 else base
        show(f"N = {n:3d}: kernel / kernel path / dense", wall, None,
             f"{wall_path * 1e3:9.2f} ms {wall_d * 1e3:10.1f} ms")  # fmt: skip
        RESULTS["modes"][n] = {
            "kernel_ms": wall * 1e3,
            "kernel_path_ms": wall_path * 1e3,
            "dense_ms": wall_d * 1e3,
        }
    r80 = RESULTS["modes"][80]["kernel_ms"] / RESULTS["modes"][10]["kernel_ms"]
    print(f"  -> N = 80 costs {r80:.2f}x N = 10 (kernel integration)")
    RESULTS["n80_over_n10"] = r80


# -- 5 -------------------------------------------------------------------------------------------
def section_cold(scenario, quick: bool) -> None:
    print("\n5. start-up, cache and memory (fresh processes)")
    script = shutil.which("cranedyn")
    exe = [script] if script else [sys.executable, "-m", "cranedyn.cli"]
    helps = []
    for _ in range(3 if quick else 5):
        t0 = time.perf_counter()
        subprocess.run([*exe, "--help"], capture_output=True, check=True)
        helps.append(time.perf_counter() - t0)
    show("cranedyn --help (best of fresh processes)", min(helps))
    RESULTS["help_s"] = min(helps)

    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) / "numba-cache"
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        code = textwrap.dedent(
            f"""
            import json, time
            t0 = time.perf_counter()
            from cranedyn.cli import main
            from cranedyn.solve import kernel as kernels
            try:
                main(["run", {str(EXAMPLE)!r}, "--json"])
            except SystemExit:
                pass
            s = kernels._run_case.stats
            print(json.dumps([time.perf_counter() - t0, sum(s.cache_hits.values()),
                              sum(s.cache_misses.values())]))
            """
        )
        runs = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=env, check=True).stdout  # fmt: skip
            runs.append(json.loads(out.strip().splitlines()[-1]))
        show("first cranedyn run, empty cache (compiles)", runs[0][0])
        show("second cranedyn run (loads the cache)", runs[1][0], None,
             f"cache hits {runs[1][1]}, misses {runs[1][2]}")  # fmt: skip
        RESULTS["cold_run_s"], RESULTS["second_run_s"] = runs[0][0], runs[1][0]
        RESULTS["second_run_recompiled"] = runs[1][2] > 0

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "hour.toml"
        (Path(tmp) / "short.toml").write_text(
            scenario.replace({"simulation.duration": 1.0}).to_toml()
        )
        path.write_text(
            scenario.replace(
                {"simulation.duration": 3600.0, "simulation.output_every": 1000}
            ).to_toml()
        )
        code = textwrap.dedent(
            f"""
            import json, time

            def reset_peak():
                # Linux keeps the peak resident size (VmHWM) across fork and exec, so a child
                # of a large process would inherit its peak: reset it to the current size.
                with open("/proc/self/clear_refs", "w") as fh:
                    fh.write("5")

            def peak_mb():
                return int(open("/proc/self/status").read().split("VmHWM:")[1].split()[0]) / 1024

            reset_peak()
            import cranedyn
            from cranedyn.solve import kernel as kernels
            cranedyn.simulate({str(path)!r}.replace("hour", "short"))  # load the kernel
            loaded = peak_mb()
            misses = sum(kernels._run_case.stats.cache_misses.values())
            reset_peak()
            t0 = time.perf_counter()
            r = cranedyn.simulate({str(path)!r})
            wall = time.perf_counter() - t0
            print(json.dumps([wall, peak_mb(), loaded, misses, r.stats["steps"], len(r.time)]))
            """
        )
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout  # fmt: skip
        wall, peak, loaded, misses, steps, rows = json.loads(out)
        show(f"1 h at dt = 1 ms ({steps:,} steps, {rows} rows kept)", wall, None,
             f"peak RSS {peak:.0f} MB")  # fmt: skip
        compiled = "compiled it" if misses else "loaded it from the cache"
        print(f"  (the process peaked at {loaded:.0f} MB before, while it {compiled})")
        RESULTS["hour_loading_peak_mb"] = loaded
        RESULTS["hour_run_s"], RESULTS["hour_peak_rss_mb"] = wall, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, shorter scipy run")
    parser.add_argument("--json", action="store_true", help="print the numbers as JSON too")
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    RESULTS["machine"] = machine()
    print("machine:", json.dumps(RESULTS["machine"]))
    scenario = cranedyn.load_scenario(EXAMPLE)
    section_reference_and_dense(scenario, repeats)
    section_solve_ivp(scenario, args.quick)
    section_modes(scenario, repeats)
    section_cold(scenario, args.quick)
    RESULTS["machine"]["load_average_1min_end"] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(RESULTS))


if __name__ == "__main__":
    main()
