"""The prescribed inputs of a step, by name, and the girder's view of the trolley.

Everything a step is *given* (not solved for) is one row of named columns, the drive row: the
trolley's position, speed and acceleration today, and, as the models grow, the hoist's rope
length and its rates or the bridge's travel. The integrators sample the whole row at the start
(right limit) and the end (left limit) of every step and hand it to the model; a payload block
reads the columns it needs by index (``row[..., D_A]``), so a new prescribed input is a new
column here and never a new argument through the integrators.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the drive row's columns, in order. Append new inputs at the end (and fill them where the
#: drive is sampled, :meth:`cranedyn.solve.reference.Drive.sample`); a zero in every column
#: but the trolley's is "nothing else happens", so a row built from x, v, a alone is valid.
#:
#: - ``x``, ``v``, ``a``: trolley position x_c (m), speed (m/s), acceleration (m/s²);
#: - ``dl``, ``ld``, ``ldd``: the hoist: the unstretched rope length's change l(t) − l(0) (m)
#:   and its rates l̇ (m/s), l̈ (m/s²), for any block with a rope (l(0) is the block's ``l``);
#: - ``released``: payload mass dropped so far (kg; a grab or magnet release);
#: - ``grounded``, ``slack``: the rope's contact state during the step, 1.0 or 0.0 (the load
#:   rests on the floor; the rope is slack). Not prescribed but decided by the integrators'
#:   events (:mod:`cranedyn.solve.events`); the step is given them as it is given the motion.
#: - ``y``, ``yd``, ``ydd``: the bridge's position Y (m), speed Ẏ (m/s) and acceleration Ÿ
#:   (m/s²) along the runway. Rows without them (:data:`PLANAR_WIDTH` columns) are a bridge
#:   that stands still: a run without a ``[bridge]`` is sampled that narrow, so it samples,
#:   copies and reads no more than before the bridge existed (:func:`drive_column` reads a
#:   column of either).
DRIVE_COLUMNS: tuple[str, ...] = (
    *("x", "v", "a", "dl", "ld", "ldd", "released", "grounded", "slack"),
    *("y", "yd", "ydd"),
)
D_X, D_V, D_A, D_DL, D_LD, D_LDD, D_RELEASED, D_GROUNDED, D_SLACK = range(9)
D_Y, D_YD, D_YDD = range(9, 12)
#: the width of drive rows without the bridge's columns
PLANAR_WIDTH = D_Y
BRIDGE_COLUMNS = DRIVE_COLUMNS[PLANAR_WIDTH:]


def drive_column(rows: np.ndarray, column: int) -> np.ndarray | float:
    """One column of drive rows (shape (C,) or (n, C)): scalar or shape (n,), zero where the
    rows are narrower than ``column`` (:data:`PLANAR_WIDTH`: the bridge stands still)."""
    if rows.shape[-1] > column:
        return rows[..., column]
    return np.zeros(rows.shape[:-1]) if rows.ndim > 1 else 0.0


def drive_row(x, v, a, **columns) -> np.ndarray:
    """A drive row (shape (C,)) or rows (shape (n, C)) from the trolley's x (m), v (m/s), a
    (m/s²) and any other columns by name (``dl=0.5``), scalars or shape (n,); the rest zero.
    Without any of the bridge's columns the rows are :data:`PLANAR_WIDTH` wide."""
    unknown = set(columns) - set(DRIVE_COLUMNS)
    if unknown:
        raise ValueError(f"unknown drive columns {sorted(unknown)}; allowed {DRIVE_COLUMNS}")
    values = {"x": x, "v": v, "a": a, **columns}
    arrays = np.broadcast_arrays(*(np.asarray(c, float) for c in values.values()))
    width = len(DRIVE_COLUMNS) if set(columns) & set(BRIDGE_COLUMNS) else PLANAR_WIDTH
    row = np.zeros((*arrays[0].shape, width))
    for name, value in zip(values, arrays, strict=True):
        row[..., DRIVE_COLUMNS.index(name)] = value
    return row


@dataclass(frozen=True)
class LoadPoint:
    """The girder's mode shapes at the trolley, and the step's drive row.

    ``phi, dphi, ddphi`` are φ (1), φ' (1/m), φ'' (1/m²), shape (N,) or (n, N) for a batch;
    ``drive`` is the drive row (:data:`DRIVE_COLUMNS`), shape (C,) or (n, C).
    """

    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    drive: np.ndarray

    @property
    def v(self) -> np.ndarray | float:
        """Trolley speed (m/s), scalar or shape (n,)."""
        return self.drive[..., D_V]

    @property
    def a(self) -> np.ndarray | float:
        """Trolley acceleration (m/s²), scalar or shape (n,)."""
        return self.drive[..., D_A]

    @property
    def bridge_acceleration(self) -> np.ndarray | float:
        """Bridge acceleration Ÿ along the runway (m/s²), scalar or shape (n,)."""
        return drive_column(self.drive, D_YDD)

    @property
    def on_span(self) -> np.ndarray | bool:
        return np.any(self.phi != 0, axis=-1)
