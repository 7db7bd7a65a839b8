"""A shear run's output directory read back: the CSV files as pandas DataFrames (units in
``df.attrs["units"]``), ``summary.json`` and ``config.toml`` as dicts, and the steady-state
statistics computed by the same Rust code that writes ``summary.json``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Dict, Optional

import numpy as np
import pandas as pd

from . import _polydem

try:  # Python 3.11+
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - older Pythons
    _toml = None

_DISTRIBUTIONS = {
    "profile": ("profile.csv", {"layer": "layer index from the bottom", "y_rel": "y/h, layer centre",
                                "rotation_per_strain": "rad per unit strain, mean |Δθ|/Δγ",
                                "signed_rotation_per_strain": "rad per unit strain, mean Δθ/Δγ"}),
    "polar_branch": ("polar_branch.csv", {"bin_start_deg": "deg", "bin_end_deg": "deg",
                                          "initial_density": "probability per degree",
                                          "steady_density": "probability per degree"}),
    "polar_orientation": ("polar_orientation.csv", {"bin_start_deg": "deg", "bin_end_deg": "deg",
                                                    "initial_density": "probability per degree",
                                                    "steady_density": "probability per degree"}),
    "rotation_pdf": ("rotation_pdf.csv", {"bin_start_rad": "rad", "bin_end_rad": "rad",
                                          "density": "probability per rad"}),
}


def _read_csv(path: Path, units: Dict[str, str]) -> pd.DataFrame:
    # pandas' default parser reads the shortest-text floats polydem writes back exactly
    # (tested against summary.json's statistics).
    df = pd.read_csv(path)
    df.attrs["units"] = {c: units.get(c, "") for c in df.columns}
    df.attrs["path"] = str(path)
    return df


class Run:
    """The files of one run directory (read when first asked for)."""

    def __init__(self, directory: os.PathLike | str):
        self.dir = Path(directory)
        if not (self.dir / "config.toml").is_file():
            raise FileNotFoundError(f"{self.dir}: not a run directory (no config.toml)")
        self._cache: Dict[str, object] = {}

    def __repr__(self) -> str:
        return f"Run({str(self.dir)!r})"

    def _csv(self, key: str, name: str, units: Dict[str, str]) -> Optional[pd.DataFrame]:
        if key not in self._cache:
            path = self.dir / name
            self._cache[key] = _read_csv(path, units) if path.is_file() else None
        return self._cache[key]  # type: ignore[return-value]

    @property
    def series(self) -> pd.DataFrame:
        """``series.csv``: one row per sample (the shear series' columns)."""
        df = self._csv("series", "series.csv", dict(_polydem.columns_of("series")))
        if df is None:
            raise FileNotFoundError(f"{self.dir}/series.csv")
        return df

    @property
    def layers(self) -> Optional[pd.DataFrame]:
        """``layers.csv``: per-layer profiles at every sample."""
        return self._csv("layers", "layers.csv", dict(_polydem.columns_of("layers")))

    @property
    def energy(self) -> Optional[pd.DataFrame]:
        """``energy.csv`` (runs with ``energy = true``)."""
        units = {"step": "steps completed", "time": "s", "strain": "shear strain γ"}
        units.update(dict(_polydem.columns_of("energy")))
        return self._csv("energy", "energy.csv", units)

    @property
    def tracks(self) -> Optional[pd.DataFrame]:
        """``tracks.csv`` (runs with ``track > 0``)."""
        return self._csv("tracks", "tracks.csv", dict(_polydem.columns_of("tracks")))

    def contacts(self, which: str = "end") -> Optional[pd.DataFrame]:
        """The contact network at the start of shear (``"start"``) or at the end (``"end"``)."""
        if which not in ("start", "end"):
            raise ValueError(f"contacts({which!r}): which is 'start' or 'end'")
        return self._csv(f"contacts_{which}", f"contacts_{which}.csv", dict(_polydem.columns_of("contacts")))

    @property
    def profile(self) -> Optional[pd.DataFrame]:
        """``profile.csv``: the rotation profile over the steady window."""
        name, units = _DISTRIBUTIONS["profile"]
        return self._csv("profile", name, units)

    @property
    def distributions(self) -> Dict[str, Optional[pd.DataFrame]]:
        """The polar distributions and the rotation PDF, by name."""
        return {k: self._csv(k, name, units) for k, (name, units) in _DISTRIBUTIONS.items() if k != "profile"}

    @property
    def snapshot_steps(self) -> list:
        """The steps of the Parquet snapshots in ``snapshots/`` (``snapshots_every``), in order."""
        d = self.dir / "snapshots"
        if not d.is_dir():
            return []
        return sorted(int(p.stem.split("-")[1]) for p in d.glob("contacts-*.parquet"))

    def snapshot(self, step: int):
        """``(grains, contacts)`` DataFrames of the snapshot at ``step``; the units of each
        column and the snapshot's ``step``, ``time``, ``strain`` and ``stress_area`` (m²) in
        ``df.attrs``. Needs pyarrow."""
        import pyarrow.parquet as pq

        frames = []
        for kind in ("grains", "contacts"):
            table = pq.read_table(self.dir / "snapshots" / f"{kind}-{step:012d}.parquet")
            df = table.to_pandas()
            meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()
                    if not k.startswith(b"ARROW") and not k.startswith(b"pandas")}
            for key in ("time", "strain", "stress_area"):
                df.attrs[key] = float(meta[key])
            df.attrs["step"] = int(meta["step"])
            df.attrs["units"] = {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in table.schema}
            frames.append(df)
        return tuple(frames)

    @property
    def summary(self) -> dict:
        """``summary.json`` as a dict."""
        if "summary" not in self._cache:
            self._cache["summary"] = json.loads((self.dir / "summary.json").read_text())
        return self._cache["summary"]  # type: ignore[return-value]

    @property
    def config(self) -> dict:
        """``config.toml`` as a dict (needs Python 3.11's tomllib)."""
        if _toml is None:
            raise RuntimeError("reading config.toml needs Python 3.11 or later (tomllib)")
        return _toml.loads((self.dir / "config.toml").read_text())

    def steady_state(self, from_strain: Optional[float] = None, to_strain: Optional[float] = None) -> Dict[str, dict]:
        """Mean, block error and sample count of every averaged column over γ ≥ ``from_strain``
        (default: the run's ``steady_from``) and, when given, γ ≤ ``to_strain``, by the Rust
        code that writes ``summary.json`` (which these numbers equal, bit for bit, over the
        run's own window)."""
        if from_strain is None:
            from_strain = float(self.config["steady_from"])
        series = self.series
        if to_strain is not None:
            series = series[series["strain"] <= to_strain]
        values = np.ascontiguousarray(series.to_numpy(dtype=np.float64))
        stats = _polydem.steady_state(list(series.columns), values, float(from_strain))
        return {k: {"mean": m, "error": e, "samples": n} for k, (m, e, n) in stats.items()}


def load_run(directory: os.PathLike | str) -> Run:
    """The run in ``directory`` (a ``polydem shear`` output directory)."""
    return Run(directory)
