"""polydem from Python: two-dimensional discrete-element simulation of convex polygonal
grains (the periodic shear cell of Peña, García-Rojo & Herrmann 2007, and samples for it).

The package mirrors the Rust crate; every computation runs in it:

* ``Shear(out, config, **keys)`` — the run of ``polydem shear`` (same keys, checks, files and
  bits), with ``run(steps=…)`` / ``run(strain=…)``, state as numpy arrays, controls,
  ``every(n, callback)`` inside the loop, ``save()`` and ``Shear.resume(out)``;
* ``generate(**options)`` and ``Packing.read(path)`` — samples;
* ``load_run(dir)`` — a run's files as pandas DataFrames, its summary as a dict, and
  ``steady_state(from_strain)`` from the Rust statistics.

Units are SI, two-dimensional: m, kg, s, N (per metre of depth); stress N/m.
"""

from ._polydem import (
    Packing,
    Shear,
    View,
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
    "__version__",
    "columns_of",
    "config_keys",
    "generate",
    "load_run",
    "resolve_config",
    "steady_state",
]
