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

#: the drive row's columns, in order: trolley position x_c (m), speed v (m/s), acceleration a
#: (m/s²); the bridge's position Y (m), speed Ẏ (m/s) and acceleration Ÿ (m/s²) along the
#: runway (zero while the bridge stands still). Append new inputs at the end (and fill them
#: where the drive is sampled, :meth:`cranedyn.solve.reference.Drive.sample`).
DRIVE_COLUMNS: tuple[str, ...] = ("x", "v", "a", "y", "yd", "ydd")
D_X, D_V, D_A, D_Y, D_YD, D_YDD = (
    DRIVE_COLUMNS.index(name) for name in ("x", "v", "a", "y", "yd", "ydd")
)
#: the width of drive rows that carry the trolley's columns alone (a run without a bridge is
#: sampled that narrow: the bridge's columns would be zeros that every step reads and copies)
TROLLEY_WIDTH = D_A + 1


def drive_column(rows: np.ndarray, column: int) -> np.ndarray | float:
    """One column of drive rows (shape (C,) or (n, C)): scalar or shape (n,), zero where the
    rows are narrower than ``column`` (rows of the trolley alone, :data:`TROLLEY_WIDTH`)."""
    if rows.shape[-1] > column:
        return rows[..., column]
    return np.zeros(rows.shape[:-1]) if rows.ndim > 1 else 0.0


def drive_row(x, v, a, y=None, yd=None, ydd=None) -> np.ndarray:
    """A drive row (shape (C,)) or rows (shape (n, C)) from the trolley's x (m), v (m/s), a
    (m/s²) and the bridge's y (m), ẏ (m/s), ÿ (m/s²), scalars or shape (n,); the other
    columns zero. Without any of the bridge's, the rows are the trolley's alone
    (:data:`TROLLEY_WIDTH` columns; read them with :func:`drive_column`)."""
    trolley = x, v, a
    if y is None and yd is None and ydd is None:
        x, v, a = np.broadcast_arrays(*(np.asarray(c, float) for c in trolley))
        row = np.empty((*x.shape, TROLLEY_WIDTH))
        row[..., D_X], row[..., D_V], row[..., D_A] = x, v, a
        return row
    bridge = tuple(0.0 if c is None else c for c in (y, yd, ydd))
    x, v, a, y, yd, ydd = np.broadcast_arrays(*(np.asarray(c, float) for c in trolley + bridge))
    row = np.zeros((*x.shape, len(DRIVE_COLUMNS)))
    row[..., D_X], row[..., D_V], row[..., D_A] = x, v, a
    row[..., D_Y], row[..., D_YD], row[..., D_YDD] = y, yd, ydd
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
