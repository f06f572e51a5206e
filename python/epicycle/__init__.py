"""epicycle: the electromechanical drive chain of a planetary gearbox, simulated.

Inverter (with faults), rotor-flux-oriented control, induction motor, shafts, an 18-DOF
planetary gearbox with time-varying mesh stiffness, bearing and mesh-error excitation, and
the load; with the signal analysis of condition monitoring. The same library as the
``epicycle`` command line, with numpy arrays in and out::

    import epicycle
    run = epicycle.simulate("steady-1200", duration=1.0)
    run["i_a"], run.fs, run.summary["mesh_hz"]

Everything here delegates to the compiled module ``epicycle._epicycle``; this file only
turns ``progress=True`` into a tqdm bar (when tqdm is installed).
"""

from __future__ import annotations

from . import _epicycle
from ._dataset import Dataset
from ._epicycle import (
    Config,
    ConfigError,
    OutputError,
    ReadError,
    Run,
    Scenario,
    SimulationError,
    analyze,
    channels,
    drive,
    faults,
    modes,
    params,
    read,
    read_tdms,
    scenarios,
    stiffness,
)
from ._sweep import sweep

__version__ = _epicycle.__version__

__all__ = [
    "Config",
    "ConfigError",
    "Dataset",
    "OutputError",
    "ReadError",
    "Run",
    "Scenario",
    "SimulationError",
    "analyze",
    "channels",
    "drive",
    "faults",
    "modes",
    "params",
    "read",
    "read_tdms",
    "run_series",
    "scenarios",
    "simulate",
    "stiffness",
    "sweep",
]


class _Bar:
    """A tqdm bar fed with absolute progress values (simulated seconds, or runs)."""

    def __init__(self, total, unit, desc):
        try:
            from tqdm.auto import tqdm
        except ImportError:  # no tqdm: no bar
            self._bar = None
            return
        self._bar = tqdm(total=total, unit=unit, desc=desc, leave=False)

    def __call__(self, value):
        if self._bar is not None:
            self._bar.update(max(0.0, min(value, self._bar.total) - self._bar.n))

    def close(self):
        if self._bar is not None:
            self._bar.close()


def _progress(progress, total, unit, desc):
    """A callable for the compiled module, and the bar to close (or None)."""
    if progress is True:
        bar = _Bar(total, unit, desc)
        return bar, bar
    if progress is False or progress is None:
        return None, None
    if callable(progress):
        return progress, None
    raise TypeError("progress is True, False or a callable taking one float")


def simulate(
    scenario,
    config=None,
    *,
    duration=None,
    channels=None,
    record_from=None,
    progress=False,
    max_memory=None,
):
    """Simulate one scenario and return a :class:`Run` with its signals in memory.

    scenario: a :class:`Scenario`, a built-in name (``epicycle.scenarios()``) or a scenario
        file (TOML).
    config: a :class:`Config`, a parameter file or TOML text; default: the built-in
        parameters (the paper's gearbox and motor).
    duration: simulated time [s], replacing the scenario's.
    channels: names of the channels to record (``epicycle.channels()``), or one name,
        replacing the scenario's; default: the scenario's (all when it names none).
    record_from: start of the recorded window [s] (``output.from_s``), replacing the
        scenario's; what comes before it is simulated, not recorded.
    progress: True for a progress bar (tqdm, when installed), or a callable given the
        simulated time [s] now and then.
    max_memory: the most the recording may take [bytes]; default: ``EPICYCLE_MAX_MEMORY``,
        else half of the machine's memory.

    The GIL is released while the run goes on, so threads run simulations in parallel;
    Ctrl-C raises ``KeyboardInterrupt`` within a fraction of a second. A scenario with a
    ``[series]`` is run with :func:`run_series`.
    """
    sc = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
    if isinstance(channels, str):
        channels = [channels]
    total = duration if duration is not None else sc.duration
    callback, bar = _progress(progress, total, "s", sc.name)
    try:
        return _epicycle.simulate(
            sc,
            config,
            duration=duration,
            channels=channels,
            record_from=record_from,
            progress=callback,
            max_memory=max_memory,
        )
    finally:
        if bar is not None:
            bar.close()


def run_series(
    scenario,
    out,
    config=None,
    *,
    jobs=None,
    formats=None,
    figures=True,
    force=False,
    restart=False,
    shard=None,
    progress=False,
    max_memory=None,
):
    """Run a scenario's series (every combination of its ``[series]`` levels) and write it.

    At ``out``: a run directory per point (the files ``epicycle simulate`` writes),
    committed as it finishes, a manifest, ``series.json`` and ``index.csv``; the same series
    into the same directory resumes (docs/datasets.md). A scenario without a series is one
    run directory, complete or absent. ``jobs`` runs at a time (default: one per core); ``formats`` a list of
    ``"csv"``, ``"npz"``, ``"mat"`` (default: all); ``figures=False`` skips the figures;
    ``force`` replaces whatever is at ``out`` (otherwise only an earlier result or an empty
    directory). ``restart=True`` starts a series over instead of resuming it;
    ``shard="K/N"`` runs the K-th of N parts (another process may run the others into the
    same directory). ``progress``: True for a bar of runs finished, or a callable given
    that count.

    Returns ``{"dir": path, "is_series": bool, "already_done": int, "runs": [...]}``,
    ``runs`` the runs this call ran as ``series.json`` lists them (levels, summary,
    indices, warnings, files) with each run's directory under ``"dir"``. For a series of
    thousands of runs, or a cluster, see :func:`sweep`.
    """
    sc = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
    callback, bar = _progress(progress, len(sc.runs), "run", sc.name)
    try:
        return _epicycle.run_series(
            sc,
            out,
            config,
            jobs=jobs,
            formats=formats,
            figures=figures,
            force=force,
            restart=restart,
            shard=shard,
            progress=callback,
            max_memory=max_memory,
        )
    finally:
        if bar is not None:
            bar.close()
