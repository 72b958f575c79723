"""``TraceSink``: stream a long simulation's rows to CSV and keep running aggregates.

``Simulation.run(duration_s, sink=TraceSink(path))`` hands the sink the rows in chunks
of ``chunk_rows`` and keeps only the last chunk itself, so a two-hour soak needs the
memory of one chunk, not of 72 000 rows. The CSV has exactly the columns and number
format of ``Trace.write_csv`` (``TRACE_COLUMNS`` then ``mode_name``; floats with
``repr``, ``nan``/``inf`` spelled out), so the same readers load either file.

The aggregates (``summary()``) are what a soak asserts on without reading the file
back: rows, simulated span, NaN and infinity counts per column, NaN in a wall column
where the command *had* a wall (``wall_n > 0``: a NaN there is a bug; with
``wall_n == 0`` NaN is how the trace says "no wall"), the smallest clearance, the
largest speeds, mean absolute wall errors, and the steps spent in each mode.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from types import TracebackType
from typing import IO, Any

import numpy as np
import numpy.typing as npt

from .trace import INT_COLUMNS, TRACE_COLUMNS

__all__ = ["NO_WALL_NAN_COLUMNS", "TraceSink"]

#: Columns that are NaN by definition when the command has no wall (``wall_n == 0``).
NO_WALL_NAN_COLUMNS: tuple[str, ...] = ("wall_d_m", "wall_theta_rad", "wall_a", "wall_b_m", "virtual_error_m")


class TraceSink:
    """A CSV file plus running aggregates, fed chunk by chunk by ``Simulation.run``.

    Args:
        path: the CSV file to create.
        chunk_rows: rows the simulation buffers before each ``write_chunk`` (>= 1).
        overwrite: replace an existing file; otherwise an existing ``path`` is a
            ``FileExistsError`` (nothing the user has is overwritten without asking).
        on_chunk: optional ``callable(sink)`` after every chunk (e.g. a memory probe).

    Use it as a context manager, or call ``close()``.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        chunk_rows: int = 4096,
        overwrite: bool = False,
        on_chunk: Any = None,
    ) -> None:
        if isinstance(chunk_rows, bool) or not isinstance(chunk_rows, int) or chunk_rows < 1:
            raise ValueError(f"chunk_rows must be an integer >= 1, got {chunk_rows!r}")
        self.path = os.fspath(path)
        self.chunk_rows = chunk_rows
        self.on_chunk = on_chunk
        self._fh: IO[str] | None = open(self.path, "w" if overwrite else "x", newline="", encoding="utf-8")
        self._writer = csv.writer(self._fh)
        self._writer.writerow((*TRACE_COLUMNS, "mode_name"))
        self.rows = 0
        self.chunks = 0
        self.first_t_s = math.nan
        self.last_t_s = math.nan
        self.nan_counts = dict.fromkeys(TRACE_COLUMNS, 0)
        self.inf_counts = dict.fromkeys(TRACE_COLUMNS, 0)
        self.nan_with_wall = 0
        self.min_clearance_m = math.inf
        self.max_abs_v_mps = 0.0
        self.max_abs_w_radps = 0.0
        self.max_abs_v_cmd_mps = 0.0
        self.max_abs_w_cmd_radps = 0.0
        self._sum_abs_true_err = 0.0
        self._n_true_err = 0
        self._sum_abs_virtual_err = 0.0
        self._n_virtual_err = 0
        self.mode_steps: dict[str, int] = {}

    # ------------------------------------------------------------------ feeding
    def write_chunk(self, columns: Mapping[str, npt.NDArray[Any]], mode_names: Sequence[str]) -> None:
        """Append ``columns`` (``{name: (rows,) array}`` for every ``TRACE_COLUMNS``
        name, rows in step order) and update the aggregates."""
        if self._fh is None:
            raise ValueError(f"TraceSink({self.path!r}) is closed")
        n = int(np.asarray(columns["t_s"]).shape[0])
        if n == 0:
            return
        cols = {
            name: np.asarray(columns[name][:n], dtype=np.int64 if name in INT_COLUMNS else np.float64)
            for name in TRACE_COLUMNS
        }
        self._aggregate(cols, mode_names, n)
        lists = [cols[name].tolist() for name in TRACE_COLUMNS]
        mode = cols["mode"].tolist()
        names = list(mode_names)
        self._writer.writerows((*(c[k] for c in lists), names[mode[k]]) for k in range(n))
        self._fh.flush()
        self.rows += n
        self.chunks += 1
        if self.on_chunk is not None:
            self.on_chunk(self)

    def _aggregate(self, cols: dict[str, npt.NDArray[Any]], mode_names: Sequence[str], n: int) -> None:
        if self.rows == 0:
            self.first_t_s = float(cols["t_s"][0])
        self.last_t_s = float(cols["t_s"][-1])
        has_wall = cols["wall_n"] > 0
        for name in TRACE_COLUMNS:
            if name in INT_COLUMNS:
                continue
            col = cols[name]
            nan = np.isnan(col)
            self.nan_counts[name] += int(nan.sum())
            self.inf_counts[name] += int(np.isinf(col).sum())
            if name in NO_WALL_NAN_COLUMNS:
                self.nan_with_wall += int((nan & has_wall).sum())
        clear = cols["clearance_m"][~np.isnan(cols["clearance_m"])]
        if clear.size:
            self.min_clearance_m = min(self.min_clearance_m, float(clear.min()))
        for attr, name in (
            ("max_abs_v_mps", "v_mps"),
            ("max_abs_w_radps", "w_radps"),
            ("max_abs_v_cmd_mps", "v_cmd_mps"),
            ("max_abs_w_cmd_radps", "w_cmd_radps"),
        ):
            col = np.abs(cols[name])
            if np.isfinite(col).any():
                setattr(self, attr, max(getattr(self, attr), float(np.max(col[np.isfinite(col)]))))
        for col_name, sum_attr, n_attr in (
            ("true_wall_error_m", "_sum_abs_true_err", "_n_true_err"),
            ("virtual_error_m", "_sum_abs_virtual_err", "_n_virtual_err"),
        ):
            col = cols[col_name]
            ok = np.isfinite(col)
            setattr(self, sum_attr, getattr(self, sum_attr) + float(np.abs(col[ok]).sum()))
            setattr(self, n_attr, getattr(self, n_attr) + int(ok.sum()))
        codes, counts = np.unique(cols["mode"], return_counts=True)
        for code, count in zip(codes.tolist(), counts.tolist(), strict=True):
            name = mode_names[code]
            self.mode_steps[name] = self.mode_steps.get(name, 0) + int(count)

    # ------------------------------------------------------------------ results
    @property
    def unexpected_nan(self) -> int:
        """NaN values that are not the documented "no wall" / "no front distance"
        markers: NaN in any column but the wall columns and ``d_front_m``, plus NaN in a
        wall column of a step that had a wall."""
        allowed = (*NO_WALL_NAN_COLUMNS, "d_front_m", "scan_stamp_s")
        return sum(c for name, c in self.nan_counts.items() if name not in allowed) + self.nan_with_wall

    def summary(self) -> dict[str, Any]:
        """The aggregates as plain data (``None`` for an undefined mean)."""
        return {
            "path": self.path,
            "rows": self.rows,
            "chunks": self.chunks,
            "first_t_s": self.first_t_s,
            "last_t_s": self.last_t_s,
            "unexpected_nan": self.unexpected_nan,
            "nan_counts": {k: v for k, v in self.nan_counts.items() if v},
            "inf_counts": {k: v for k, v in self.inf_counts.items() if v},
            "nan_with_wall": self.nan_with_wall,
            "min_clearance_m": self.min_clearance_m,
            "max_abs_v_mps": self.max_abs_v_mps,
            "max_abs_w_radps": self.max_abs_w_radps,
            "max_abs_v_cmd_mps": self.max_abs_v_cmd_mps,
            "max_abs_w_cmd_radps": self.max_abs_w_cmd_radps,
            "mean_abs_true_wall_error_m": self._sum_abs_true_err / self._n_true_err if self._n_true_err else None,
            "mean_abs_virtual_error_m": (
                self._sum_abs_virtual_err / self._n_virtual_err if self._n_virtual_err else None
            ),
            "mode_steps": dict(self.mode_steps),
        }

    # ------------------------------------------------------------------ file
    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> TraceSink:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
