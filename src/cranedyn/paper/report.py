"""The paper's study as files: figures, the table of key numbers, and an HTML report.

:func:`reproduce` runs every study of :mod:`cranedyn.paper.studies` and writes into one folder::

    index.html          the report: every figure, the table, a paragraph per study
    fig02_*.png ...     the figures, named after the paper's figure numbers
    table.csv, table.md the key numbers beside the paper's
    summaries.json      the summary of every run
    scenarios/*.toml    the exact scenario of every run (rerun any with ``cranedyn run``)

Every file is written atomically, so a rerun into the same folder replaces the files one by
one and an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import csv
import html
import io
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..result import atomic_write
from . import studies

#: file stem -> (paper's figure, study id, caption)
FIGURES: dict[str, tuple[str, str, str]] = {
    "fig02_motion_profiles": (
        "Fig. 2",
        "4.2.2",
        "The three acceleration curves (constant, sine, ramp) with the acceleration time equal "
        "to the swing period of a 20 m cable, and their speed and displacement.",
    ),
    "fig03_moving_mass": (
        "Fig. 3",
        "4.1.1",
        "Midspan deflection of the 10 m beam under the 70 kg moving mass, the moving force of "
        "the same weight, and Frýba's closed-form series for the moving force.",
    ),
    "fig04_swing_validation": (
        "Fig. 4",
        "4.1.2",
        "Swing angle of the section 4.1.2 case against the closed-form swing of a small-angle "
        "pendulum on a rigid support; A, B, C mark where acceleration, cruise and deceleration "
        "begin.",
    ),
    "fig05_speeds": (
        "Fig. 5",
        "4.2.1",
        "Midspan deflection for the three maximum trolley speeds (acceleration time 5 s).",
    ),
    "fig06_phase_planes": (
        "Fig. 6",
        "4.2.2",
        "Swing phase planes for the constant (a), sine (b) and ramp (c) acceleration curves "
        "when the acceleration time equals the swing period; the trolley starts at A, cruises "
        "from B and decelerates from C.",
    ),
    "fig07_with_without_constant": (
        "Fig. 7",
        "4.2.3",
        "Midspan deflection with (solid) and without (dashed) payload swing, constant "
        "acceleration, for each cable length.",
    ),
    "fig08_difference_constant": (
        "Fig. 8",
        "4.2.3",
        "With-minus-without midspan deflection of Fig. 7.",
    ),
    "fig09_with_without_sine": (
        "Fig. 9",
        "4.2.3",
        "As Fig. 7 for the sine acceleration curve.",
    ),
    "fig10_with_without_ramp": (
        "Fig. 10",
        "4.2.3",
        "As Fig. 7 for the ramp acceleration curve.",
    ),
    "fig11_difference_sine": (
        "Fig. 11",
        "4.2.3",
        "With-minus-without midspan deflection of Fig. 9.",
    ),
    "fig12_difference_ramp": (
        "Fig. 12",
        "4.2.3",
        "With-minus-without midspan deflection of Fig. 10.",
    ),
}

#: the file stem of a figure's paper-consistent variant, drawn beside it in the report
VARIANT_SUFFIX = "_paper_consistent"
_VARIANTS = {
    "fig05_speeds": "Fig. 5, paper-consistent: the girder starts at rest, undeformed, with "
    "1.3 % modal damping; the maxima rise with speed as in the paper.",
    **{
        stem: f"{FIGURES[stem][0]}, paper-consistent: acceleration time "
        f"{studies.PAPER_CONSISTENT_ACCEL_TIME:g} s; the shortest cable differs most."
        for stem in FIGURES
        if FIGURES[stem][1] == "4.2.3"
    },
}
FIGURES.update(
    {
        stem + VARIANT_SUFFIX: (
            f"{FIGURES[stem][0]}, {studies.PAPER_CONSISTENT}",
            FIGURES[stem][1],
            text,
        )
        for stem, text in _VARIANTS.items()
    }
)

TABLE_COLUMNS = ("study", "quantity", "case", "value", "unit", "paper", "note")


def study_figures(res: studies.StudyResults):
    """Yield ``(stem, Figure)`` for every figure of :data:`FIGURES`, one at a time."""
    from ..model.girder import ModalGirder
    from ..viz import plots

    runs = res.runs
    yield (
        "fig02_motion_profiles",
        plots.motion_profiles(
            {p: runs[f"4.2.2/{p}"].scenario for p in studies.PROFILES},
            title="the three acceleration curves, acceleration time = swing period of l = 20 m",
        ),
    )

    mass, force = runs["4.1.1/mass"], runs["4.1.1/force"]
    s = mass.scenario
    g = ModalGirder.from_scenario(s)
    weight = (s.trolley.mass + s.payload.mass) * s.simulation.gravity
    t_ref = np.linspace(0.0, float(mass.time[-1]), 1001)
    w_ref = studies.fryba_midspan_deflection(
        t_ref, g.length, g.flexural_rigidity, g.mass_per_length, weight, s.motion.max_speed
    )
    static = weight * g.length**3 / (48 * g.flexural_rigidity)
    yield "fig03_moving_mass", plots.moving_mass_validation(mass, force, t_ref, w_ref, static)

    swing = runs["4.1.2/swing"]
    ref = studies.run_swing_reference(swing)
    yield "fig04_swing_validation", plots.swing_validation(swing, ref)

    # the paper's maxima are for its crane: not drawn beside another crane's
    paper = (
        {f"v_max = {v:g} m/s": mm for v, mm in studies.PAPER_SPEEDS_MAX_DEFLECTION_MM.items()}
        if res.crane is None
        else None
    )
    for study, suffix, how in (
        ("4.2.1", "", "static start, undamped"),
        ("4.2.1p", VARIANT_SUFFIX, f"{studies.PAPER_CONSISTENT}: rest start, ζ = 1.3 %"),
    ):
        speeds = {
            f"v_max = {v:g} m/s": runs[f"{study}/v={v:g}"]
            for v in studies.PAPER_SPEEDS_MAX_DEFLECTION_MM
        }
        title = f"midspan deflection, three maximum speeds, t_a = 5 s\n({how})"
        yield "fig05_speeds" + suffix, plots.deflection_comparison(speeds, title, paper)

    planes = {}
    for i, p in enumerate(studies.PROFILES):
        r = runs[f"4.2.2/{p}"]
        peak = r.summary()["max_abs_trolley_acceleration_m_s2"]
        planes[f"({'abc'[i]}) {p}: peak a = {peak:.4f} m/s²"] = r
    yield (
        "fig06_phase_planes",
        plots.phase_planes(
            planes, "swing phase planes, acceleration time = swing period (l = 20 m)"
        ),
    )

    numbers = {"constant": ("07", "08"), "sine": ("09", "11"), "ramp": ("10", "12")}
    short = studies.PAPER_CONSISTENT_ACCEL_TIME
    for study, suffix, how in (
        ("4.2.3", "", "t_a = 5 s"),
        ("4.2.3p", VARIANT_SUFFIX, f"{studies.PAPER_CONSISTENT}: t_a = {short:g} s"),
    ):
        for profile in studies.PROFILES:
            keys = [k for k in runs if k.startswith(f"{study}/{profile}/l=")]
            labels = {k: "l = " + k.rsplit("=", 1)[1] + " m" for k in keys}
            fig_with, fig_diff = numbers[profile]
            yield (
                f"fig{fig_with}_with_without_{profile}{suffix}",
                plots.with_without(
                    {labels[k]: runs[k] for k in keys},
                    runs[f"{study}/{profile}/without"],
                    f"midspan deflection with and without swing, {profile} acceleration\n({how})",
                ),
            )
            yield (
                f"fig{fig_diff}_difference_{profile}{suffix}",
                plots.differences(
                    {labels[k]: res.differences[k] for k in keys},
                    f"with minus without swing, {profile} acceleration\n({how})",
                ),
            )


def _format(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else str(value)
    return str(value)


def write_table(rows: list[dict[str, Any]], out: Path) -> tuple[Path, Path]:
    """Write the table as ``table.csv`` and ``table.md`` in ``out``."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=TABLE_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _format(row[k]) for k in TABLE_COLUMNS})
    csv_path = atomic_write(out / "table.csv", lambda tmp: tmp.write_text(buffer.getvalue()))
    md = markdown_table(rows)
    md_path = atomic_write(out / "table.md", lambda tmp: tmp.write_text(md))
    return csv_path, md_path


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The table as GitHub Markdown."""
    head = "| " + " | ".join(TABLE_COLUMNS) + " |\n|" + "---|" * len(TABLE_COLUMNS) + "\n"
    body = "".join(
        "| " + " | ".join(_format(r[k]).replace("|", "\\|") for k in TABLE_COLUMNS) + " |\n"
        for r in rows
    )
    return head + body


def _value(rows, study, quantity, case) -> float:
    for r in rows:
        if r["study"] == study and r["quantity"] == quantity and r["case"] == case:
            return r["value"]
    raise KeyError((study, quantity, case))


def study_paragraphs(rows: list[dict[str, Any]], crane: str | None = None) -> dict[str, str]:
    """One paragraph per study: what it shows, with its numbers."""
    v = lambda *key: _value(rows, *key)  # noqa: E731
    mass = v("4.1.1", "max midspan deflection", "moving mass (simulated)")
    force = v("4.1.1", "max midspan deflection", "moving force (simulated)")
    fryba = v("4.1.1", "max midspan deflection", "moving force (Fryba series)")
    swing_err = v("4.1.2", "max |simulated - rigid-support closed form|", "swing angle")
    swing_max = v("4.1.2", "max |swing angle|", "simulated")
    speeds = [
        r for r in rows if r["quantity"] == "max midspan deflection" and r["study"] == "4.2.1"
    ]
    variant = f"{studies.PAPER_CONSISTENT}: "
    rising = [
        v("4.2.1", variant + "max midspan deflection", f"v_max = {s:g} m/s")
        for s in studies.PAPER_SPEEDS_MAX_DEFLECTION_MM
    ]
    short = {
        (p, length): v(
            "4.2.3",
            variant + "max |with - without swing| midspan deflection",
            f"{p}, l = {length:g} m",
        )
        for p in studies.PROFILES
        for length in (6.0, 22.0)
    }
    speed_text = ", ".join(f"{r['value']:.2f} mm ({r['case']})" for r in speeds)
    res = {p: v("4.2.2", "residual swing amplitude", p) for p in studies.PROFILES}
    peaks = {p: v("4.2.2", "peak trolley acceleration", p) for p in studies.PROFILES}
    diffs = [r for r in rows if r["quantity"].startswith("max |with - without")]
    largest = max(diffs, key=lambda r: r["value"])
    l_res = v("4.2.3", "resonance cable length 4g/omega_1^2 (unloaded)", "sqrt(g/l) = omega_1/2")
    l_res_loaded = v(
        "4.2.3", "resonance cable length, load at midspan (one mode)", "sqrt(g/l) = omega/2"
    )
    omega_1 = v(
        "4.2.3", "girder fundamental frequency omega_1 (unloaded)", "(pi/L)^2 sqrt(EI/rho A)"
    )
    deflection = v("4.2.1", "max midspan deflection", "v_max = 0.4167 m/s")
    return {
        "4.1.1": (
            f"A 70 kg mass crosses the 10 m beam at 3.34 m/s (Fig. 3). The simulated moving force "
            f"reaches {force:.3f} mm at midspan, against {fryba:.3f} mm for Frýba's closed-form "
            f"series: this checks the girder, the modal expansion and the integrator. The moving "
            f"mass ({mass:.3f} mm) differs because its inertia, equal here to the beam's own "
            "mass, lowers the loaded frequency and shifts the response. The paper's two "
            "reference curves (moving finite elements, and a second published solution) are "
            "lost; the closed form stands in for them."
        ),
        "4.1.2": (
            f"The payload starts at θ(0) = −0.01 rad under a 6 m beam and the trolley accelerates "
            f"for 15 s, cruises 30 s and decelerates 15 s (Fig. 4). The largest swing is "
            f"{swing_max:.4f} rad, and the simulated swing stays within {swing_err:.2g} rad of "
            "the closed-form swing of a small-angle pendulum on a rigid support (the flexible "
            "girder, the finite angle and the time step make the difference). The reference "
            "data of the paper's Fig. 4 are lost; the beam, the masses and the 5 m cable are "
            "assumed."
        ),
        "4.2.1": (
            f"The crane moves at three maximum speeds with a 5 s acceleration time (Fig. 5). "
            f"Maximum midspan deflections: {speed_text}"
            + (
                "; the paper reports 34.65, 34.68 and 34.69 mm for its crane. "
                if crane is None
                else " (the paper's numbers are for its own crane and are not set beside these). "
            )
            + "As in the paper, the speed barely changes the maximum: the accelerations "
            "are small; but these runs start from a static girder and are flat, while the "
            "paper's maxima rise by 0.04 mm (see the paper-consistent variant below). "
            + (
                "The crane's parameters are assumed (the paper's table is lost), with I chosen "
                "to match the paper's static deflection, so only the near-independence of speed "
                "is a real comparison."
                if crane is None
                else f"These runs use {crane}, not the paper's crane."
            )
        ),
        "4.2.2": (
            "With the acceleration time equal to the 20 m cable's swing period, the three "
            f"curves peak at {peaks['constant']:.4f}, {peaks['sine']:.4f} and "
            f"{peaks['ramp']:.4f} m/s² (constant, sine, ramp; Fig. 2), the paper's 0.0464, "
            "0.0729 and 0.0928 m/s². In the phase planes (Fig. 6) the constant curve returns "
            f"to the origin (residual swing {res['constant']:.2g} rad) while the sine and ramp "
            f"curves end far from it ({res['sine']:.4f} and {res['ramp']:.4f} rad), as the "
            "paper observes: a constant acceleration lasting a whole period cancels its own "
            "swing, the smoother curves do not."
        ),
        "4.2.1p": (
            f"Paper-consistent variant (Fig. 5, right): the same three runs with the girder "
            f"starting at rest, undeformed (initial_girder = rest), and 1.3 % modal damping, a "
            f"usual value for a steel girder. The maxima are {rising[0]:.3f}, {rising[1]:.3f} "
            f"and {rising[2]:.3f} mm: they rise with speed by "
            f"{rising[2] - rising[0]:.3f} mm, as the paper's 34.65, 34.68 and 34.69 mm do "
            "(0.04 mm). What produces the trend: at the start the trolley and payload load the "
            "girder suddenly, which sets it vibrating. The heavy load rides on the girder and "
            "carries the vibration to midspan; there the loaded fundamental is about a quarter "
            "of the bare girder's, so the modal damping (given for the bare girder's "
            "frequencies) damps the vibration slowly, and a faster trolley reaches midspan "
            "with more of it left. A moving force has no mass to lower the frequency and gives "
            "no trend; a static start has no start-up vibration (today's runs, flat at "
            "34.646 mm); an undamped rest start keeps all of it (about 40 mm, flat). The "
            "paper's trend therefore says that its girder most likely started undeformed and "
            "was lightly damped, physically or numerically (a Newmark γ above ½ damps much the "
            "same); the exact numbers depend on that damping, on g and on the start."
        ),
        "4.2.3p": (
            f"Paper-consistent variant (Figs. 7-12, right): the same runs with an acceleration "
            f"time of {studies.PAPER_CONSISTENT_ACCEL_TIME:g} s, short against every cable's "
            f"swing period (4.9 s at 6 m to 9.4 s at 22 m). Now the shortest cable differs "
            f"most, as the paper finds: {short[('constant', 6.0)]:.3f} mm at 6 m against "
            f"{short[('constant', 22.0)]:.3f} mm at 22 m (constant; sine "
            f"{short[('sine', 6.0)]:.3f} / {short[('sine', 22.0)]:.3f}, ramp "
            f"{short[('ramp', 6.0)]:.3f} / {short[('ramp', 22.0)]:.3f} mm). A short acceleration "
            "is an impulse: it leaves a swing of amplitude A ≈ v_max/√(g l) whatever the curve, "
            "and a swing of amplitude A changes the wheel load by m_p g A² = m_p v_max²/l at "
            "twice the swing frequency, which the girder follows quasi-statically: the "
            "difference falls as 1/l. With the 5 s of today's runs the acceleration lasts about "
            "the 6 m cable's swing period and leaves that cable nearly still, so it differs "
            "least. The paper's observation therefore points to an acceleration time short "
            "against the swing periods, not the 5 s of its section 4.2.1."
        ),
        "4.2.3": (
            "Midspan deflection with payload swing (pendulum model) and without it (payload "
            "fixed to the trolley, the same total mass) for cable lengths across 6-22 m "
            f"(Figs. 7-12). The largest difference is {largest['value']:.3g} mm "
            f"({largest['case']}), {100 * largest['value'] / deflection:.2g} % of the "
            f"{deflection:.4g} mm maximum deflection (the paper finds the swing's effect "
            "small when the swing angle is small). The girder's fundamental "
            f"frequency is {omega_1:.2f} rad/s, so the pendulum would be at half of it for a "
            f"cable of {l_res * 1e3:.1f} mm ({l_res_loaded * 1e3:.0f} mm with the load's mass "
            "at midspan), "
            + (
                "far shorter than any cable studied, which is the paper's explanation."
                if l_res_loaded < 6.0
                else "within reach of the cable lengths studied: a resonance to look for."
            )
        ),
    }


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto; padding: 0 1rem;
       color: #222; line-height: 1.45; }
figure { margin: 1.5rem 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.92rem; color: #444; }
table { border-collapse: collapse; font-size: 0.85rem; width: 100%; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.4rem; text-align: left; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.note { background: #fff8e1; padding: 0.5rem 0.8rem; border-left: 4px solid #f0b400; }
.pair { display: flex; gap: 1rem; } .pair figure { flex: 1; margin: 1rem 0; }
"""


def render_html(
    rows: list[dict[str, Any]],
    figures: list[str],
    quick: bool,
    title: str,
    crane: str | None = None,
) -> str:
    """The report as one HTML page; ``figures`` are the PNG file names beside it.

    ``crane`` names the user's crane the section 4.2 studies ran on (None: the assumed
    representative set).
    """
    e = html.escape
    paragraphs = study_paragraphs(rows, crane)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{e(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{e(title)}</h1>",
        "<p>The numerical studies of section 4 of “moving mass with pendulum swing passing a "
        "beam”, rerun with cranedyn. Deflections are downward positive, in mm; angles in "
        "rad.</p>",
        '<p class="note">The paper\'s parameter table is lost. Where its numbers are not '
        "preserved in its text, the runs use the representative QD-300t/31m set (marked "
        'ASSUMED in the table and in the scenario files under <a href="scenarios/">'
        "<code>scenarios/</code></a>: rerun any of them with <code>cranedyn run</code>).</p>",
    ]
    if quick:
        parts.append(
            '<p class="note">Quick mode: coarse time step and few modes, a preview only. Run '
            "<code>cranedyn reproduce</code> without <code>--quick</code> for the study.</p>"
        )
    for study, meta in studies.STUDIES.items():
        parts.append(f"<h2>{e(study)} {e(meta['title'])} ({e(meta['figures'])})</h2>")
        parts.append(f"<p>{e(paragraphs[study])}</p>")
        where = meta["parameters"]
        if crane is not None and study.startswith("4.2"):
            where = f"the paper's motion and cable lengths; crane: {crane}"
        parts.append(f"<p><small>Parameters: {e(where)}.</small></p>")
        if study + "p" in paragraphs:
            parts.append(f"<p>{e(paragraphs[study + 'p'])}</p>")

        def figure(name: str) -> str:
            stem = Path(name).stem
            number, _, caption = FIGURES[stem]
            return (
                f'<figure id="{e(stem)}"><img src="{e(name)}" alt="{e(number)}: '
                f'{e(caption)}"><figcaption><b>{e(number)}.</b> {e(caption)}</figcaption>'
                "</figure>"
            )

        for name in figures:
            stem = Path(name).stem
            if FIGURES[stem][1] != study or stem.endswith(VARIANT_SUFFIX):
                continue  # another study's, or a variant drawn beside its figure below
            variant = f"{stem}{VARIANT_SUFFIX}{Path(name).suffix}"
            if variant in figures:  # as run (left) and paper-consistent (right)
                parts.append(f'<div class="pair">{figure(name)}{figure(variant)}</div>')
            else:
                parts.append(figure(name))
    parts.append("<h2>Key numbers</h2>")
    parts.append(
        '<p>Also as <a href="table.csv">table.csv</a> and <a href="table.md">table.md</a>; '
        'every run\'s summary is in <a href="summaries.json">summaries.json</a>.</p>'
    )
    parts.append(
        "<table><thead><tr>" + "".join(f"<th>{e(c)}</th>" for c in TABLE_COLUMNS) + "</tr>"
        "</thead><tbody>"
    )
    for r in rows:
        cells = []
        for c in TABLE_COLUMNS:
            cls = ' class="num"' if c in ("value", "paper") else ""
            cells.append(f"<td{cls}>{e(_format(r[c]))}</td>")
        parts.append("<tr>" + "".join(cells) + "</tr>")
    parts.append("</tbody></table></body></html>\n")
    return "\n".join(parts)


def reproduce(
    out: str | Path,
    quick: bool = False,
    crane=None,
    progress: Callable[[str, float], None] | None = None,
) -> Path:
    """Run every study of the paper and write the figures, the table and ``index.html``.

    Parameters
    ----------
    out : path
        Output folder (created if needed; files in it are replaced).
    quick : bool
        Coarse settings for a preview (see :func:`cranedyn.paper.studies.plan`).
    crane : Scenario, optional
        Run the crane studies on this crane instead of the representative set.
    progress : callable, optional
        ``progress(description, fraction_done)`` with the fraction of all the work in [0, 1].

    Returns
    -------
    Path
        The report ``out/index.html``.
    """
    out = Path(out)
    runs = studies.plan(quick=quick, crane=crane)
    n_steps = len(runs) + len(FIGURES) + 1  # runs, figures, and the files at the end

    def on_run(key: str, index: int, count: int, fraction: float) -> None:
        if progress is not None:
            progress(f"run {key}", (index + fraction) / n_steps)

    label = None if crane is None else (crane.title or "user crane")
    res = studies.run_studies(runs, progress=on_run, quick=quick, crane=label)
    rows = studies.table_rows(res)
    names = []
    from ..viz.plots import save_figure

    for i, (stem, fig) in enumerate(study_figures(res)):
        if progress is not None:
            progress(f"figure {stem}", (len(runs) + i) / n_steps)
        # a preview needs no print resolution, and rendering is most of its time
        dpi = 72 if quick else 120
        names.append(save_figure(fig, out / f"{stem}.png", dpi=dpi).name)
    if progress is not None:
        progress("table and report", (n_steps - 1) / n_steps)
    write_table(rows, out)
    for key, scenario in runs.items():
        name = key.replace("/", "_").replace("=", "") + ".toml"
        text = scenario.to_toml()
        atomic_write(out / "scenarios" / name, lambda tmp, text=text: tmp.write_text(text))
    summaries = {key: r.summary() for key, r in res.runs.items()}
    text = json.dumps(summaries, indent=1)
    atomic_write(out / "summaries.json", lambda tmp: tmp.write_text(text))
    title = "cranedyn: the paper's study" + (" (quick preview)" if quick else "")
    if label is not None:
        title += f" on {label}"
    page = render_html(rows, names, quick, title, crane=label)
    path = atomic_write(out / "index.html", lambda tmp: tmp.write_text(page, encoding="utf-8"))
    if progress is not None:
        progress("done", 1.0)
    return path
