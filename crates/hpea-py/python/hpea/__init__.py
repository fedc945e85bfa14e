"""hpea-safety from Python: if this robot arm hits a person, how hard does it hit, and is
that within ISO/TS 15066?

Every function is a call of the Rust library the ``hpea`` command line uses, with the same
defaults (the paper's scenario, Rouzbeh et al. 2019, Fig. 7) and the same results:

- :func:`impact` returns the objects of ``hpea impact --format json`` (with ``trace=True``
  also the time traces as numpy arrays);
- :func:`sweep` returns the columns of ``results.csv`` of ``hpea sweep`` as numpy arrays
  (``pandas.DataFrame(hpea.sweep(...))`` works), built in memory;
- :func:`max_speed`, :func:`validate` and :func:`report` are ``hpea max-speed``,
  ``hpea validate`` and ``hpea report``;
- :mod:`hpea.distributed` runs a sweep's shards on a ``dask.distributed`` cluster;
- :func:`check_trajectory` is ``hpea check-trajectory`` in memory: the columns of its
  ``results.csv`` as numpy arrays and its ``summary.json`` as a dict;
- :class:`Robot` is a robot arm from a URDF (``hpea robot``): ``Robot.from_urdf(path)``,
  its mass matrix and ``reflected_mass(q, link, point, direction)``.

Bad input raises :class:`ValueError` with the command line's message (field, value, allowed
range), and a bool given for a number raises :class:`TypeError` naming the argument (``True``
is not 1 m/s); a simulation that went non-finite raises :class:`SimulationError`. Long calls
release the GIL and run in parallel; Ctrl-C interrupts a sweep between chunks of points, a
trajectory check between contacts, ``validate`` at the next case and ``report`` at the next
section.
"""

from ._hpea import (
    CHUNK,
    Robot,
    SimulationError,
    __version__,
    check_trajectory,
    impact,
    max_speed,
    report,
    sweep,
    validate,
)

__all__ = [
    "CHUNK",
    "Robot",
    "SimulationError",
    "__version__",
    "check_trajectory",
    "distributed",
    "impact",
    "max_speed",
    "report",
    "sweep",
    "validate",
]


def __getattr__(name):
    # `hpea.distributed` imports dask only when it is used.
    if name == "distributed":
        import importlib

        return importlib.import_module(".distributed", __name__)
    raise AttributeError(f"module 'hpea' has no attribute {name!r}")
