"""polydem from Python: two-dimensional discrete-element simulation of convex polygonal
grains (the periodic shear cell of Peña, García-Rojo & Herrmann 2007, and samples for it).

The package mirrors the Rust crate; every computation runs in it:

* ``Shear(out, config, **keys)`` — the run of ``polydem shear`` (same keys, checks, files and
  bits), with ``run(steps=…)`` / ``run(strain=…)``, state as numpy arrays, controls,
  ``every(n, callback)`` inside the loop, ``save()`` and ``Shear.resume(out)``;
* ``WallBox(packing, sides=stress(p), ends=velocity(v))`` — a packing between four driven
  walls, run in stages until a condition holds (the experiment layer's wall box);
* ``generate(**options)`` and ``Packing.read(path)`` — samples;
* ``load_run(dir)`` — a run's files as pandas DataFrames, its summary as a dict, and
  ``steady_state(from_strain)`` from the Rust statistics.

Units are SI, two-dimensional: m, kg, s, N (per metre of depth); stress N/m.
"""

from ._polydem import (
    Packing,
    Shear,
    View,
    WallBox,
    __version__,
    columns_of,
    config_keys,
    generate,
    resolve_config,
    steady_state,
)
from .runs import Run, load_run

__all__ = [
    "Packing",
    "Run",
    "Shear",
    "View",
    "WallBox",
    "__version__",
    "columns_of",
    "config_keys",
    "generate",
    "load_run",
    "resolve_config",
    "steady_state",
    "force",
    "stress",
    "velocity",
]


def velocity(v: float) -> tuple:
    """A wall pair's drive: each wall inwards at ``v`` m/s (negative: outwards)."""
    return ("velocity", float(v))


def force(f: float) -> tuple:
    """A wall pair's drive: each wall free along its axis under the inward force ``f``, N."""
    return ("force", float(f))


def stress(sigma: float, relax_speed: float = 5.0) -> tuple:
    """A wall pair's drive: a stress servo at ``sigma`` N/m relaxing at ``relax_speed`` m/s."""
    return ("stress", float(sigma), float(relax_speed))
