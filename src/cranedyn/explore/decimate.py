"""The rows of the time histories worth sending to the page: a min/max envelope per pixel pair.

A plot 460 pixels wide cannot show 2,000 rows: most of them fall on a pixel column that
another row already covers. The page's redraw costs in proportion to the rows it receives
(parsing, the glyphs' spatial index, stroking the lines), so the explorer sends only, for
each column, the rows of its smallest and largest value in every bin of :data:`BIN_PIXELS`
pixels of the time axis, plus the first and last row. A line through those rows has the
same extremes in every bin as the full one, so its envelope on screen is the same to within
a bin's width; a fast girder vibration shows as its band, not as a moiré, which keeping
every k-th row would give. The phase plane, drawn from the same rows, passes through every
bin's extremes of the swing angle and rate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: pixels of the time axis per bin (each bin keeps each column's min and max rows)
BIN_PIXELS = 2


def envelope_rows(t: np.ndarray, columns: Sequence[np.ndarray], pixels: int) -> np.ndarray:
    """Indices of the rows to draw, increasing.

    Parameters
    ----------
    t : array, shape (n,)
        Non-decreasing times (s) of the rows.
    columns : sequence of arrays, each shape (n,)
        The plotted values; the rows of each one's min and max in every bin are kept.
    pixels : int
        Width (pixels) of the time axis the rows are drawn on.

    Returns
    -------
    ndarray of int, shape (m,)
        ``m <= n``; the first and last row are always kept.
    """
    n = len(t)
    bins = max(1, pixels // BIN_PIXELS)
    if n <= 2 * bins or t[-1] <= t[0]:
        return np.arange(n)
    # bin of each row: t is non-decreasing, so the bins are runs of consecutive rows
    where = np.minimum(((t - t[0]) * (bins / (t[-1] - t[0]))).astype(np.int64), bins - 1)
    starts = np.flatnonzero(np.r_[True, where[1:] != where[:-1]])
    ends = np.r_[starts[1:], n] - 1
    keep = [np.array([0, n - 1])]
    for values in columns:
        # sort each bin's rows by value (bins stay in order): a bin's first row is its min,
        # its last its max
        order = np.lexsort((values, where))
        keep += [order[starts], order[ends]]
    return np.unique(np.concatenate(keep))
