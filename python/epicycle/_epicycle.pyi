"""Types of the compiled module (crates/epicycle-python). Units are SI unless a name says
otherwise (``_rpm``, ``_mm``, ``_n_m``); every array is float64."""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

__version__: str

Array: TypeAlias = npt.NDArray[np.float64]
PathLike: TypeAlias = str | os.PathLike[str]
Progress: TypeAlias = Callable[[float], object] | None

class ConfigError(ValueError):
    """A parameter or scenario value that breaks a rule (message: key, rule, fix)."""

    path: str | None
    help: str | None

class SimulationError(RuntimeError):
    """A run that diverged (message: the part, its parameters, what to try)."""

class OutputError(OSError):
    """A result that could not be written; nothing was written."""

class ReadError(OSError):
    """A signal file that cannot be read (format, contents or size)."""

def params() -> dict[str, Any]:
    """The default parameter tree (units in the keys)."""

class Config:
    """A checked parameter set: defaults, a file over them, values by dotted path."""

    def __init__(self) -> None: ...
    @staticmethod
    def from_toml(source: PathLike) -> Config: ...
    def with_values(self, values: Mapping[str, float]) -> Config: ...
    def with_faults(
        self,
        *,
        gear: Sequence[Mapping[str, Any]] | None = None,
        bearing: Sequence[Mapping[str, Any]] | None = None,
    ) -> Config: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def __getitem__(self, path: str) -> Any: ...
    @property
    def source(self) -> str: ...
    @property
    def values(self) -> list[tuple[str, float]]: ...

def scenarios() -> list[dict[str, Any]]:
    """The built-in scenarios: name, duration_s, description."""

def channels(planets: int = 3, config: Config | None = None) -> list[dict[str, str]]:
    """The recorder's channels: name, unit, description (with a config: its planets and sensors)."""

def faults() -> list[dict[str, Any]]:
    """Every gear-fault and bearing-defect kind with its fields (name, unit, default, meaning)."""

class Scenario:
    """What to simulate; optionally a series of runs."""

    @staticmethod
    def load(source: PathLike) -> Scenario: ...
    @staticmethod
    def builtin(name: str) -> Scenario: ...
    @staticmethod
    def from_toml(source: PathLike) -> Scenario: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Scenario: ...
    def replace(
        self,
        *,
        duration: float | None = None,
        channels: Sequence[str] | None = None,
        record_from: float | None = None,
        seed: int | None = None,
        noise_seed: int | None = None,
    ) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def channels(self) -> list[str]: ...
    @property
    def is_series(self) -> bool: ...
    @property
    def runs(self) -> list[str]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...

class Run:
    """A finished run: read-only arrays per channel, units, summary, save()."""

    @property
    def fs(self) -> float: ...
    @property
    def time(self) -> Array: ...
    @property
    def signals(self) -> dict[str, Array]: ...
    @property
    def groups(self) -> dict[str, dict[str, Any]]: ...
    @property
    def acquisition(self) -> list[dict[str, Any]]: ...
    @property
    def units(self) -> dict[str, str]: ...
    @property
    def channels(self) -> list[dict[str, str]]: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def wall_time_s(self) -> float: ...
    @property
    def real_time_factor(self) -> float: ...
    @property
    def solver(self) -> dict[str, Any]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def config(self) -> Config: ...
    def __getitem__(self, name: str) -> Array: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...
    def save(
        self,
        path: PathLike,
        *,
        formats: Sequence[str] | None = None,
        figures: bool = True,
        force: bool = False,
    ) -> dict[str, Any]: ...

def simulate(
    scenario: Scenario | PathLike,
    config: Config | PathLike | None = None,
    *,
    duration: float | None = None,
    channels: Sequence[str] | None = None,
    record_from: float | None = None,
    progress: Progress = None,
    max_memory: float | None = None,
) -> Run: ...
def run_series(
    scenario: Scenario | PathLike,
    out: PathLike,
    config: Config | PathLike | None = None,
    *,
    jobs: int | None = None,
    formats: Sequence[str] | None = None,
    figures: bool = True,
    force: bool = False,
    restart: bool = False,
    shard: str | None = None,
    progress: Progress = None,
    max_memory: float | None = None,
) -> dict[str, Any]: ...
def read(path: PathLike, channel: str | None = None, *, fs: float | None = None) -> dict[str, Any]:
    """A signal file: {"fs", "signals", "units", "scalars"}."""

def read_tdms(path: PathLike) -> dict[str, Any]:
    """Everything of a TDMS file: properties (strings too), groups, channels with data."""

def stiffness(
    config: Config | PathLike | None = None,
    *,
    harmonics: int | None = None,
    out: PathLike | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """Gear geometry and mesh stiffness: {"summary", "stiffness", "units"}."""

def modes(
    config: Config | PathLike | None = None,
    *,
    speed_rpm: float | None = None,
    max_speed_rpm: float | None = None,
    harmonics: int | None = None,
    max_freq_hz: float | None = None,
    out: PathLike | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """Natural frequencies and the Campbell diagram: {"summary", "modes", "campbell", "units"}."""

def drive(
    config: Config | PathLike | None = None,
    *,
    supply: str | None = None,
    speed_rpm: float | None = None,
    load_n_m: float | None = None,
    duration: float | None = None,
    faults: str | Sequence[Mapping[str, Any]] | None = None,
    out: PathLike | None = None,
    formats: Sequence[str] | None = None,
    figures: bool = True,
    force: bool = False,
) -> dict[str, Any]:
    """The motor and its supply alone: {"summary", "signals", "units"}."""

def analyze(
    x: npt.ArrayLike,
    fs: float,
    *,
    rpm: float | None = None,
    band: tuple[float, float] | None = None,
    envelope: bool = False,
    stft: bool = False,
    window: str = "hann",
    peaks: int = 10,
    kind: str | None = None,
    supply_hz: float | None = None,
    slip: float | None = None,
    tolerance_hz: float | None = None,
    name: str = "signal",
    unit: str = "",
    config: Config | PathLike | None = None,
    out: PathLike | None = None,
    kurtogram: bool = False,
    levels: int | None = None,
    bearing: str | dict[str, float] | None = None,
    tsa: bool | Literal["shaft", "planetary"] | None = None,
    tacho: npt.ArrayLike | None = None,
    pulses_per_rev: int = 1,
    speed: npt.ArrayLike | None = None,
    shaft_teeth: int | None = None,
    indicators: bool = False,
    order: bool = False,
    cepstrum: bool = False,
    samples_per_tooth: int = 16,
    window_teeth: float | None = None,
    sensor_deg: float = 0.0,
    baseline: npt.ArrayLike | None = None,
    baseline_speed: npt.ArrayLike | None = None,
    baseline_tacho: npt.ArrayLike | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """Indices, spectrum, peaks, envelope, STFT and the expected lines of a signal;
    kurtogram, TSA (of a shaft, or the planetary windowed one) and gear indicators,
    order spectrum and map, cepstrum."""

class SeriesWriter:
    """The client's side of a sweep: the manifest of a series directory."""

    def __init__(
        self,
        scenario: Scenario | PathLike,
        out: PathLike,
        config: Config | PathLike | None = None,
        *,
        label: str = "sweep",
        restart: bool = False,
        force: bool = False,
        formats: Sequence[str] | None = None,
        figures: bool = True,
    ) -> None: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def out(self) -> os.PathLike[str]: ...
    def pending(self) -> list[int]: ...
    def task(self, index: int) -> tuple[Any, ...]: ...
    def record(self, line: str) -> None: ...
    def record_failure(self, index: int, message: str) -> None: ...
    def finish(self) -> dict[str, Any]: ...
    def close(self) -> None: ...

def run_point(
    scenario_toml: str,
    config_name: str,
    config_text: str,
    values: Sequence[tuple[str, float]],
    index: int,
    out: PathLike,
    formats: Sequence[str],
    figures: bool,
) -> str:
    """Run and commit one point of a sweep; its manifest line (JSON)."""
