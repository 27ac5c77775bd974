"""A run's time series on disk: CSV with a ``name [units]`` header, one column per declared quantity.

The YADE run writes it (standard library and numpy only); the analysis reads it
back into pandas (imported only there, since YADE's python has no pandas).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from analysis import quantities


def header() -> list[str]:
    """The CSV header: ``name [units]`` of every quantity of :data:`analysis.quantities.SERIES`."""
    return [f"{q.name} [{q.units}]" for q in quantities.SERIES]


def write_series(path: str | os.PathLike, series: np.ndarray) -> None:
    """Time series as CSV, every value in full precision, written atomically."""
    path = os.fspath(path)
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header())
        writer.writerows([[repr(float(v)) for v in row] for row in series])
    os.replace(tmp, path)


def read_series(path: str | Path):
    """A run's time-series CSV as a pandas DataFrame; the header's units go into ``attrs["units"]``."""
    import pandas as pd

    frame = pd.read_csv(path)
    units = {}
    names = []
    for column in frame.columns:
        name, _, unit = column.partition(" [")
        names.append(name)
        units[name] = unit.rstrip("]")
    frame.columns = names
    frame.attrs["units"] = units
    return frame
