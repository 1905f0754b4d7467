"""Type stubs of compliance_display (the Rust module built from crates/python)."""

import os
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Literal, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str
COLUMNS: list[str]
"""The per-tick log's column names, in order, units in the names (`t_s`, `x_mm`, ...)."""
COLUMN_DECIMALS: list[int]
"""Decimals the CSV writes each column with."""

class ScenarioError(ValueError):
    """A scenario value was refused; the message is `file: key: reason`."""

    key: str
    file: str
    reason: str

class InvalidRunError(RuntimeError):
    """A run finished but is not valid (diverged, at its limits, oscillating, frozen)."""

    problems: list[str]
    result: dict[str, Any]

class Scenario:
    """A validated scenario; every key of its TOML file is an attribute
    (dotted name with `_` for `.`, units in the name). Setting one runs the
    loader's checks and raises ScenarioError naming the key."""

    # The most used keys (all keys: `keys()`; every one is an attribute).
    name: str
    description: str
    duration_s: float
    seed: int
    experiment_displayed_axis: str
    experiment_field_plane: str
    experiment_settle_s: float
    experiment_min_displacement_mm: float
    geometry_base_radius_mm: float
    geometry_platform_radius_mm: float
    geometry_standard_height_mm: float
    geometry_stroke_mm: float
    plant_bore_mm: float
    plant_rod_mm: float
    plant_mass_kg: float
    plant_viscous_n_s_per_m: float
    plant_coulomb_friction_n: float
    plant_pressure_time_constant_ms: float
    plant_pressure_gain_kpa_per_v: float
    plant_supply_pressure_kpa: float
    plant_valve_limit_v: float
    nominal_mass_kg: float
    nominal_viscous_n_s_per_m: float
    sensors_adc_bits: int
    sensors_dac_bits: int
    sensors_position_noise_um: float
    sensors_pressure_noise_pa: float
    control_sample_period_ms: float
    control_plant_substeps: int
    control_force_time_constant_ms: float
    control_reference_poles_rad_per_s: list[float]
    control_observer_time_constant_ms: float
    stiffness_x_n_per_mm: float
    stiffness_y_n_per_mm: float
    stiffness_z_n_per_mm: float
    stiffness_rotational_n_m_per_rad: float
    stiffness_bump: list[dict[str, Any]]
    operator_press_force_n: list[float]
    operator_ramp_s: float
    operator_coupling_stiffness_n_per_mm: float
    operator_coupling_damping_n_s_per_m: float
    operator_coupled_axes: list[str]
    operator_centre_mm: list[float]
    operator_motion: dict[str, Any]
    operator_motion_kind: str

    @staticmethod
    def load(name_or_path: str) -> Scenario:
        """A built-in by name (`Scenario.built_ins()`) or a TOML file by path."""
    @staticmethod
    def from_toml(text: str, source: str = "<string>") -> Scenario:
        """Parses and validates scenario TOML text."""
    @staticmethod
    def built_ins() -> list[str]:
        """The names of the built-in scenarios."""
    def to_toml(self) -> str:
        """The scenario as TOML, every key written."""
    def keys(self) -> list[str]:
        """The dotted keys of every value."""
    def get(self, key: str) -> Any:
        """The value at a dotted key."""
    def set(self, key: str, value: Any) -> None:
        """Sets a dotted key with the loader's checks."""
    def replace(self, **changes: Any) -> Scenario:
        """A copy with the given attributes changed."""
    def to_dict(self) -> dict[str, Any]:
        """The whole scenario as a nested dict."""
    def __getattr__(self, name: str) -> Any: ...
    def __setattr__(self, name: str, value: Any) -> None: ...

class Snapshot(Mapping[str, Any]):
    """One instant of a simulation, as plain data (a read-only mapping)."""

    def keys(self) -> list[str]: ...  # type: ignore[override]
    def to_dict(self) -> dict[str, Any]: ...
    def __getitem__(self, key: str) -> Any: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...

class Simulation:
    """A running simulation of a scenario, one control tick at a time."""

    time_s: float
    ticks: int
    sample_period_s: float
    scenario: Scenario

    def __init__(self, scenario: Scenario) -> None: ...
    def step(self, n: int = 1) -> None:
        """Advances n control ticks (no log)."""
    def run(self, seconds: float) -> dict[str, npt.NDArray[np.float64]]:
        """Runs `seconds` (GIL released); the log as one array per CSV column."""
    def sample(self) -> dict[str, float]:
        """The current state's row of the log."""
    def snapshot(self) -> Snapshot:
        """Everything a frame shows."""
    def set_target_mm(self, x: float, y: float, z: float) -> None:
        """Holds the fingertip's target at (x, y, z) mm."""
    def release_target(self) -> None:
        """Gives the target back to the scenario's motion."""
    def set_press_n(self, fx: float, fy: float, fz: float) -> None:
        """Presses with (fx, fy, fz) N from now on."""
    def stiffness_at(self, points_mm: npt.ArrayLike, axis: str | None = None) -> npt.NDArray[np.float64]:
        """The field at (n, 3) points (mm), N/mm (N m/rad on a rotational axis)."""

def render(
    source: Simulation | Snapshot,
    size: tuple[int, int] = (1280, 720),
    view: str = "iso",
    camera: tuple[float, float, float] | None = None,
    map: bool = True,
) -> npt.NDArray[np.uint8]:
    """A frame as an (h, w, 4) uint8 RGBA array (headless GPU; RuntimeError without an adapter)."""

def adapter() -> str:
    """The headless adapter `render` uses."""

class Recording(TypedDict):
    """What `record` wrote."""

    path: str
    format: Literal["gif", "apng", "mp4"]
    frames: int
    bytes: int
    fps: int
    size: tuple[int, int]
    duration_s: float

def record(
    source: Simulation | Scenario | str | None,
    path: str | os.PathLike[str],
    duration_s: float | None = None,
    fps: int = 30,
    size: tuple[int, int] = (640, 360),
    view: str = "iso",
    camera: tuple[float, float, float] | None = None,
    map: bool = True,
    frames_dir: str | os.PathLike[str] | None = None,
    replay: str | os.PathLike[str] | None = None,
) -> Recording:
    """Records a GIF (.gif), APNG (.png) or MP4 (.mp4, ffmpeg) as the CLI's `record` does.

    Frame k shows t = k / fps (from a Simulation's current time; the
    simulation is not moved). The file appears only when complete. ValueError
    names a bad argument; RuntimeError without a GPU adapter or, for .mp4,
    without ffmpeg; KeyboardInterrupt on Ctrl-C (nothing written).
    """

def experiment(scenario: Scenario, check: bool = True) -> dict[str, Any]:
    """Runs the scenario to its end: columns, metrics, validity (InvalidRunError when not valid)."""

def identify(scenario: Scenario) -> dict[str, Any]:
    """Fits the nominal model from sensor data: fitted, plant, nominal, residual."""

def stability(
    scenario: Scenario,
    coupling_n_per_mm: float = 1.0,
    periods_s: Sequence[float] | None = None,
    observer_s: Sequence[float] | None = None,
    steps: int = 40,
) -> dict[str, Any]:
    """The stable stiffness range over T_s x T_q, with simulated checks."""

def sweep(
    scenarios: Sequence[Scenario],
    metrics: Sequence[str] | None = None,
    threads: int | None = None,
) -> list[dict[str, Any]]:
    """Runs the scenarios on a thread pool; one row of metrics each."""

def metric_names() -> list[str]:
    """The names of the metrics `experiment` and `sweep` report."""
