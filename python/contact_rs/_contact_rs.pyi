"""Contact-transition force control after Xu, Han and Tso (2000), in Rust (pyo3 extension).

Use the package ``contact_rs``, which re-exports everything here.
"""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, ClassVar, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "AboveNyquistError",
    "ArrayError",
    "ConfigError",
    "ContactError",
    "Controller",
    "Controllers",
    "DtypeError",
    "FieldTypeError",
    "ImproperError",
    "MODES",
    "Measurement",
    "NegativeError",
    "NonFiniteError",
    "NotPositiveError",
    "OrderTooHighError",
    "OutOfRangeError",
    "Output",
    "Plant",
    "RecordingError",
    "Run",
    "Scenario",
    "Sensors",
    "ShapeError",
    "SingularError",
    "SweepResult",
    "Truth",
    "UnknownFieldError",
    "UnknownNameError",
    "UnorderedError",
    "VERDICTS",
    "__version__",
    "check_grid",
    "external_run",
    "frequency_response",
    "loop_bandwidth_hz",
    "read_run",
    "simulate",
    "spectral_radius",
    "sweep",
    "tustin",
]

__version__: str
VERDICTS: list[str]

_F64 = npt.NDArray[np.float64]
_TF = tuple[tuple[float, ...], tuple[float, ...]]

class ContactError(Exception):
    """Base class of every contact_rs error."""

    field: str | None
    value: Any

class ConfigError(ContactError, ValueError):
    """An invalid configuration or argument; `field` names it and `value` is the bad value."""

class NonFiniteError(ConfigError):
    """A value is NaN or infinite."""

class NegativeError(ConfigError):
    """A value must not be negative."""

class NotPositiveError(ConfigError):
    """A value must be positive (a period, a mass, a threshold)."""

class ImproperError(ConfigError):
    """A transfer function is not proper (numerator order above the denominator's, or a zero denominator)."""

class OrderTooHighError(ConfigError):
    """A transfer function has more coefficients than allowed."""

class AboveNyquistError(ConfigError):
    """A frequency at or above the Nyquist frequency 1/(2 dt)."""

class UnorderedError(ConfigError):
    """A pair of limits is not ordered (need low < high)."""

class OutOfRangeError(ConfigError):
    """A value outside its admissible range."""

class SingularError(ConfigError):
    """The bilinear transform is singular at this sample period."""

class UnknownNameError(ConfigError):
    """An unknown environment, feedback, topology, contact-model, loop or field name."""

class UnknownFieldError(UnknownNameError, AttributeError):
    """An unknown Scenario field (also an AttributeError, so getattr(s, name, default) works)."""

class FieldTypeError(ConfigError, TypeError):
    """A value of the wrong Python type for its field."""

class ArrayError(ConfigError):
    """An array argument of the wrong dtype or shape."""

class DtypeError(ArrayError):
    """An array argument of the wrong dtype (need real numbers)."""

class ShapeError(ArrayError):
    """An array argument of the wrong shape (need one dimension)."""

class RecordingError(ContactError, OSError):
    """An MCAP recording could not be written or read."""

@final
class Scenario:
    """A complete configuration of one closed-loop run: the rig (link, sensors, actuator), the
    environment, the controller (laws, feedback, thresholds) and the desired-force profile.

    Every field is an attribute, readable and settable by its flat name (``Scenario.fields()``;
    ``Scenario.field_docs()`` gives the Rust path, type and meaning of each). Scenarios are
    plain values: ``==`` compares every field, ``copy()`` / ``replace(**fields)`` copy, and they
    pickle. Setting a field checks its type at once (``FieldTypeError``); its value is checked
    by ``validate()`` and ``simulate`` (a ``ConfigError`` subclass naming the field).
    """

    __hash__: ClassVar[None]  # type: ignore[assignment]

    # generated scenario-fields by `CONTACT_WRITE_DOCS=1 cargo test --release --test docs_current`: begin
    dt: float
    """Control period (paper: 1e-3). Unit: s. Range: > 0."""
    duration: float
    """Length of the run. Unit: s. Range: > 0."""
    f_d: float
    """Desired force f_d (paper: 2.9). Unit: N. Range: > 0, at most sensor_range_force."""
    pulse_start: float | None
    """Start of the f_d pulse (Figs. 9-10); None: no pulse. Unit: s. Range: >= 0."""
    pulse_duration: float | None
    """Length of the f_d pulse; None: no pulse. Unit: s. Range: >= 0."""
    pulse_amplitude: float | None
    """Height of the f_d pulse; None: no pulse. Unit: N. Range: finite, |f_d + amplitude| <= sensor_range_force."""
    disturbance_start: float | None
    """Start of the torque disturbance pulse tau_n of eq. (1); None: none. Unit: s. Range: >= 0."""
    disturbance_duration: float | None
    """Length of the torque disturbance pulse; None: none. Unit: s. Range: >= 0."""
    disturbance_amplitude: float | None
    """Height of the torque disturbance pulse; None: none. Unit: N m. Range: finite."""
    feedback: str
    """Feedbacks connected in contact: 'integral' (Fig. 4), 'velocity' (Fig. 5), 'accel_velocity' (Fig. 7)."""
    topology: str
    """How G_a and G_v combine: 'cascade' (eq. (9)) or 'parallel'."""
    g_f: _TF
    """Force law G_f (num, den), descending powers of s (eq. (24): 48/s). Range: proper, at most the law length of coefficients, finite."""
    g_a: _TF
    """Acceleration law G_a (eq. (24): 3.96e6/((s+30)(s+219))). Range: proper, at most the law length of coefficients, finite."""
    g_v: _TF
    """Velocity law G_v (eq. (24): 4100/(s+75)). Range: proper, at most the law length of coefficients, finite."""
    g_p: _TF
    """Free-motion position law G_p (not in the paper: 500). Range: proper, at most the law length of coefficients, finite."""
    epsilon: float
    """Contact threshold: contact when f_f >= epsilon (paper: 10 % of f_d). Unit: N. Range: > 0."""
    loss_threshold: float
    """Contact lost when f_f < loss_threshold ... Unit: N. Range: > 0, <= epsilon."""
    loss_dwell: float
    """... for at least this long. Unit: s. Range: >= 0."""
    settle_band: float
    """Settled when |f_d - f_f| <= settle_band * f_d (a fraction) ... Range: > 0, < 1."""
    settle_dwell: float
    """... for at least this long. Unit: s. Range: >= 0."""
    settle_min_time: float
    """... and no earlier than this long after contact (0: no least time). Unit: s. Range: >= 0."""
    impact_duration: float
    """Impact phase from the first sample in contact, with its push of impact_gain (0: none). Unit: s. Range: >= 0."""
    approach_speed: float
    """Free-motion reference speed of the tip (paper: 0.195). Unit: m/s. Range: >= 0."""
    command_min: float
    """Lower command limit (anti-windup on G_f); -inf: none. Range: not NaN, < command_max, not +inf."""
    command_max: float
    """Upper command limit; inf: none. Range: not NaN, > command_min, not -inf."""
    post_contact_gain: float
    """Factor on G_f in post-contact mode (1: the paper; bumpless at the switch). Range: > 0."""
    impact_gain: float
    """Impact-phase push per unit of the largest force sensed since contact above impact_threshold (0: the paper). Unit: command per sensed unit. Range: finite."""
    impact_threshold: float
    """Sensed force below which an impact gets no push. Unit: sensed units. Range: finite."""
    impact_release: float
    """Time constant of the push's release after the impact phase (0: at once). Unit: s. Range: >= 0."""
    gain_window: float
    """Window after contact of the force-loop gain estimate that G_f is divided by (0: none). Unit: s. Range: >= 0."""
    loop_gain: float
    """Nominal force-loop gain k_s k_amp / l of the estimate (0: none). Unit: sensed units per command unit. Range: >= 0."""
    loop_momentum: float
    """Nominal tip momentum per tachometer unit k_s m l / k_t of the estimate. Unit: sensed units s per tachometer unit. Range: finite."""
    stopped_gain: float
    """Factor on G_f in the transition after the gain estimate's window where the tip stopped within it (1: none). Range: > 0."""
    sensor_range_position: float
    """Largest valid |position| reading; beyond it the controller faults. Unit: rad. Range: > 0."""
    sensor_range_velocity: float
    """Largest valid |velocity| reading. Unit: tachometer units. Range: > 0."""
    sensor_range_acceleration: float
    """Largest valid |acceleration| reading. Unit: accelerometer units. Range: > 0."""
    sensor_range_force: float
    """Largest valid |force| reading (and |f_d|). Unit: sensed units. Range: > 0."""
    prewarp_hz: float | None
    """Tustin prewarp frequency of every law; None: plain bilinear. Unit: Hz. Range: > 0, below the Nyquist frequency 1/(2 dt), or None."""
    inertia: float
    """Link inertia J about the joint (eq. (1)). Unit: kg m^2. Range: > 0."""
    link_length: float
    """Link length l, joint to tip. Unit: m. Range: > 0."""
    friction: float
    """Viscous joint friction. Unit: N m s/rad. Range: >= 0."""
    environment: str
    """Surface: 'sponge', 'cardboard', 'steel' (sets a Kelvin-Voigt k_e, b_e), or 'custom' when edited (setting 'custom' changes nothing)."""
    contact_model: str
    """Contact law: 'kelvin_voigt' (eq. (2): k_e, b_e) or 'hunt_crossley' (hc_k, hc_lambda, hc_n)."""
    k_e: float
    """Kelvin-Voigt stiffness k_e (eq. (2)). Unit: N/m. Range: >= 0."""
    b_e: float
    """Kelvin-Voigt damping B_e (eq. (2)). Unit: N s/m. Range: >= 0."""
    hc_k: float
    """Hunt-Crossley stiffness k. Unit: N/m^n. Range: >= 0."""
    hc_lambda: float
    """Hunt-Crossley damping lambda. Unit: s/m. Range: >= 0."""
    hc_n: float
    """Hunt-Crossley exponent n. Range: >= 1, finite."""
    unilateral: bool
    """True: the surface pushes but never pulls (f_e >= 0); False: eq. (2) literally."""
    force_gain: float
    """Force sensor gain k_s (eq. (3)). Range: finite, |x| <= contact_core::plant::MAX_SENSOR_SCALE."""
    force_noise: float
    """Force sensor noise standard deviation. Unit: sensed units. Range: >= 0, at most contact_core::plant::MAX_SENSOR_SCALE."""
    tachometer_gain: float
    """Tachometer output per rad/s. Unit: per rad/s. Range: finite, |x| <= contact_core::plant::MAX_SENSOR_SCALE."""
    tachometer_noise: float
    """Tachometer noise standard deviation. Unit: sensed units. Range: >= 0, at most contact_core::plant::MAX_SENSOR_SCALE."""
    accelerometer_gain: float
    """Accelerometer output per rad/s^2 of joint acceleration. Unit: per rad/s^2. Range: finite, |x| <= contact_core::plant::MAX_SENSOR_SCALE."""
    accelerometer_bandwidth_hz: float
    """Accelerometer -3 dB bandwidth (paper: 200). Unit: Hz. Range: > 0, below 1/(2 h) for the RK4 sub-step h."""
    accelerometer_resolution: float
    """Accelerometer quantisation of the tip acceleration (paper: 1e-5 g). Unit: m/s^2. Range: 0 or a normal positive number."""
    accelerometer_noise: float
    """Accelerometer noise standard deviation. Unit: m/s^2. Range: >= 0, at most contact_core::plant::MAX_SENSOR_SCALE."""
    encoder_counts_per_rev: float
    """Encoder counts per revolution; 0: ideal. Range: >= 0."""
    amplifier_gain: float
    """Amplifier gain. Unit: N m per command unit. Range: finite."""
    torque_limit: float
    """Torque saturation |tau_a|; inf: none. Unit: N m. Range: > 0 (inf: none)."""
    substeps: int
    """RK4 sub-steps per control period. Range: 1 to contact_core::plant::MAX_SUBSTEPS."""
    gap: float
    """Initial tip distance from the surface. Unit: m. Range: >= 0."""
    initial_speed: float
    """Initial tip speed toward the surface. Unit: m/s. Range: finite."""
    seed: int
    """Seed of the sensor noise."""
    # generated scenario-fields: end
    @classmethod
    def paper(cls, environment: str, feedback: str, **fields: Any) -> Scenario:
        """One of the nine runs of Figs. 4, 5 and 7; keyword arguments override fields."""
    @classmethod
    def paper_analytic(cls, environment: str, feedback: str, **fields: Any) -> Scenario:
        """One of the nine runs of Figs. 4, 5 and 7 with the analytic laws of eq. (15) in place of
        the filters of eq. (24): G_f = k_f/s, G_v = k_v, G_a = k_a/s with k_f = 48,
        k_v = 4100/75 and k_a = 3.96e6/219 (the mid-band asymptotes of eq. (24)); G_p unchanged.
        Keyword arguments override fields."""
    @classmethod
    def pulse(cls, environment: str, feedback: str, **fields: Any) -> Scenario:
        """The f_d pulse run of Figs. 9-10 (50 ms pulse of +f_d at 0.6 s, in post-contact, 1.5 s long)."""
    @classmethod
    def robust(cls, environment: str, **fields: Any) -> Scenario:
        """The robust law of docs/robust-law.md on `environment` (1 s, no pulse); keyword arguments
        override fields (the pulse fields give the Figs. 9-10 run)."""
    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Scenario:
        """A scenario from a dict of fields (as `to_dict` returns); missing fields take the values
        of `Scenario.paper("steel", "accel_velocity")`."""
    @staticmethod
    def fields() -> list[str]:
        """The names of every field, in the order they are applied."""
    @staticmethod
    def field_docs() -> list[tuple[str, str, str, str]]:
        """`(field, rust_path, python_type, description)` for every field."""
    def to_dict(self) -> dict[str, Any]:
        """Every field as a plain dict (round-trips through `from_dict`)."""
    def copy(self) -> Scenario:
        """A copy."""
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: Any, /) -> Scenario: ...
    def replace(self, **fields: Any) -> Scenario:
        """A copy with some fields changed."""
    def validate(self) -> None:
        """Raises the `ConfigError` that `simulate` would raise, naming the field and its value."""
    def __setattr__(self, name: str, value: Any, /) -> None: ...
    def __delattr__(self, name: str, /) -> None: ...
    def __dir__(self) -> list[str]: ...
    def __reduce__(self) -> tuple[Callable[[dict[str, Any]], Scenario], tuple[dict[str, Any]]]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Run:
    """The result of one closed-loop run: per-tick numpy arrays (one row per control period),
    the metrics and the mode events."""

    @property
    def t(self) -> _F64:
        """Time of each tick, s."""
    @property
    def force(self) -> _F64:
        """Sensed force f_f, N."""
    @property
    def force_desired(self) -> _F64:
        """Desired force f_d(t), N."""
    @property
    def command(self) -> _F64:
        """Actuator command."""
    @property
    def position(self) -> _F64:
        """Measured joint angle, rad."""
    @property
    def velocity(self) -> _F64:
        """Measured joint velocity (tachometer units)."""
    @property
    def acceleration(self) -> _F64:
        """Measured joint acceleration (accelerometer units)."""
    @property
    def mode(self) -> npt.NDArray[np.uint8]:
        """Mode code per tick (0 free, 1 transition, 2 post_contact, 3 fault)."""
    @property
    def f_e(self) -> _F64:
        """True reaction force f_e of eq. (2), N."""
    @property
    def theta(self) -> _F64:
        """True joint angle, rad."""
    @property
    def omega(self) -> _F64:
        """True joint velocity, rad/s."""
    @property
    def u_f(self) -> _F64:
        """Force-law term G_f (f_d - f_f)."""
    @property
    def u_p(self) -> _F64:
        """Position-law term (free motion)."""
    @property
    def u_v(self) -> _F64:
        """Velocity-law term."""
    @property
    def u_a(self) -> _F64:
        """Acceleration-law term."""
    @property
    def error(self) -> _F64:
        """Force error f_d - f_f, N (the third panel of the paper's figures)."""
    @property
    def metrics(self) -> dict[str, Any]:
        """Figures of merit (`contact_core::metrics::Report`)."""
    @property
    def events(self) -> list[dict[str, Any]]:
        """Mode switches: dicts with tick, t, from, to, cause."""
    @property
    def bounces(self) -> int | None:
        """Contact losses after first contact as the 1 kHz samples see them
        (`metrics["bounces"]`)."""
    @property
    def truth_bounces(self) -> int | None:
        """Contact losses counted on the plant's own contact state between samples (every
        crossing out of the surface, located inside the integrator's sub-steps;
        `metrics["truth_bounces"]`): at least `bounces`, and more where the tip leaves and
        returns between two samples. None for a run read back from a recording."""
    @property
    def scenario(self) -> Scenario | None:
        """The scenario that produced the run; for `read_run`, rebuilt from the recorded
        configuration (`simulate` of it replays the recording bit for bit)."""
    @property
    def info(self) -> dict[str, Any]:
        """Where the run came from: `{}` for `simulate`; for `read_run` the path, the recorded
        configuration JSON, `complete` (a whole file whose every CRC checked), `damage` (why
        reading stopped early, or None), `has_truth`, and the run metadata."""
    @staticmethod
    def channels() -> list[str]:
        """Names of the per-tick array attributes."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    @staticmethod
    def _from_state(state: dict[str, Any]) -> Run: ...
    def __len__(self) -> int: ...

@final
class SweepResult:
    """The results of a sweep: one row per run, in the order of the cartesian product of the grid
    (last axis fastest). Pickles; `SweepResult.concat` joins the results of consecutive row
    ranges of one grid (the chunks of a sweep on an executor)."""

    @property
    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """`{name: numpy array}`: the swept fields, then every metric (`verdict` as strings,
        `verdict_code` as uint8; undefined figures are NaN)."""
    @property
    def axes(self) -> list[str]:
        """The swept field names, in grid order."""
    @property
    def traces(self) -> list[Run] | None:
        """One `Run` per row when `traces=True`, else None."""
    @property
    def base(self) -> Scenario:
        """The scenario the grid's values are applied to (row `i` is `base` with the values of row
        `i`, applied in the field table's order)."""
    @property
    def rows(self) -> range:
        """The rows of the grid these results hold, `range(start, stop)` (the whole grid unless
        the sweep ran with `rows=`)."""
    def scenario(self, i: int) -> Scenario:
        """The scenario of row `i` (counted from the first row these results hold)."""
    def to_pandas(self) -> Any:
        """The columns as a pandas DataFrame (needs pandas)."""
    def to_arrow(self) -> Any:
        """The columns as a pyarrow Table (needs pyarrow): transfer-function axes become structs
        of `num` and `den` lists, and the schema metadata holds the axes and the base scenario."""
    def to_polars(self) -> Any:
        """The columns as a polars DataFrame (needs polars and pyarrow)."""
    def to_parquet(self, path: str | PathLike[str]) -> None:
        """Writes the columns to a Parquet file (needs pyarrow), as `to_arrow` gives them."""
    @staticmethod
    def concat(parts: Sequence[SweepResult]) -> SweepResult:
        """The results of consecutive row ranges of one sweep, joined in order."""
    def _digest(self) -> str: ...
    def _axis_columns(self, start: int, stop: int) -> dict[str, npt.NDArray[Any]]: ...
    def _row_scenario(self, i: int) -> Scenario: ...
    def _part(
        self,
        rows: range | tuple[int, int],
        columns: dict[str, npt.NDArray[Any]],
        traces: list[Run] | None,
    ) -> SweepResult: ...
    @staticmethod
    def _from_state(
        scenario: Scenario,
        grid: dict[str, list[Any]],
        rows: tuple[int, int],
        columns: dict[str, npt.NDArray[Any]],
        traces: list[Run] | None,
    ) -> SweepResult: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __len__(self) -> int: ...

def simulate(scenario: Scenario, record: str | PathLike[str] | None = None) -> Run:
    """Runs `scenario` (the GIL released while it runs; Ctrl-C stops it within a few
    milliseconds, closing any recording first); with `record`, also writes an MCAP file.
    A run whose trace would exceed 4 GiB is refused (`OutOfRangeError` naming `duration`)."""

def sweep(
    scenario: Scenario,
    grid: Mapping[str, Sequence[Any]],
    *,
    traces: bool = False,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    rows: range | tuple[int, int] | None = None,
) -> SweepResult:
    """Runs `scenario` over the cartesian product of `grid` (field name -> sequence of values);
    `rows` runs only those rows of the grid (a `range` with step 1)."""

def check_grid(
    scenario: Scenario, grid: Mapping[str, Sequence[Any]], *, threads: int | None = None
) -> int:
    """The number of runs of a sweep grid, after checking every row's configuration (raising the
    error `sweep` would raise) on worker threads with the GIL released."""

def tustin(
    num: npt.ArrayLike, den: npt.ArrayLike, dt: float, prewarp_hz: float | None = None
) -> tuple[_F64, _F64]:
    """Tustin (bilinear) discretisation of `num(s)/den(s)` (descending powers of s) at period `dt`,
    optionally prewarped at `prewarp_hz`; returns `(b, a)` in powers of z^-1 with `a[0] == 1`."""

def frequency_response(
    scenario: Scenario, loop: str, f_hz: npt.ArrayLike | None = None
) -> tuple[_F64, _F64, _F64]:
    """The frequency response of a discrete closed loop of `scenario`: `(f_hz, magnitude_db,
    phase_deg)` (phase unwrapped)."""

def loop_bandwidth_hz(scenario: Scenario, loop: str) -> float | None:
    """The 3-dB bandwidth of a closed loop of `scenario`, Hz (the lowest frequency where the gain
    falls to 1/sqrt(2) of its DC value), or None if it does not below Nyquist."""

def spectral_radius(scenario: Scenario, loop: str) -> float | None:
    """The spectral radius of a discrete closed loop of `scenario` (below 1: stable), or None
    when the loop has no state."""

def read_run(path: str | PathLike[str]) -> Run:
    """Reads an MCAP recording (written by `simulate(..., record=path)` or by contact-io's runner)
    back into a `Run`. Its metrics are recomputed from the recorded ticks (energy terms are not
    recorded, so they are None); `info` holds the configuration JSON and whether the file was
    complete. A file cut short or damaged reads up to its first damaged chunk (`info["damage"]`
    says where); a file that is not a recording raises `RecordingError`. `scenario` is rebuilt
    from the recorded configuration: `simulate(read_run(p).scenario)` replays the recording bit
    for bit; a configuration with missing or unknown fields raises `RecordingError` naming them."""

def external_run(
    scenario: Scenario,
    ticks: Mapping[str, npt.NDArray[np.float64] | npt.NDArray[np.bool_]],
    *,
    plant: str,
    info: dict[str, Any] | None = None,
    record: str | PathLike[str] | None = None,
) -> Run:
    """The `Run` of a loop stepped outside Rust (another simulator, with `Sensors` measuring it
    and `Controller` commanding). `ticks` maps `position`, `velocity`, `acceleration`, `force`
    (the sensors' readings), `command` (what the controller returned and the plant applied),
    `theta`, `omega`, `alpha`, `x`, `f_e`, `tau_a` (the plant's true state) to float64 arrays and
    `in_contact` to a bool array, one value per tick of the scenario. The ticks are replayed
    through the scenario's controller and contact-io's runner, so the metrics, events, trace and
    (with `record`) the MCAP recording are `simulate`'s, from the same code; the energy terms are
    None. `info` becomes the run's `info`, with `plant` (also in the recording's metadata). A
    replayed command that differs from `ticks["command"]` raises `ConfigError` naming the tick;
    a missing or short channel `ShapeError`, a wrong dtype `DtypeError`."""

# The stepping API: the scenario's controller, plant and sensors one tick at a time.

MODES: tuple[str, str, str, str]
"""The mode names by code (``Run.mode``, ``Controllers.mode``): free, transition, post_contact,
fault."""

@final
class Output:
    """What one ``Controller.update`` returns."""

    @property
    def command(self) -> float:
        """The command to the actuator (after the command limits; zero in fault)."""
    @property
    def mode(self) -> str:
        """The mode this tick ran in ("free", "transition", "post_contact", "fault")."""
    @property
    def event(self) -> dict[str, Any] | None:
        """The mode switch of this tick (a dict like ``Run.events``' entries), or None."""
    @property
    def u_f(self) -> float:
        """The force-law term G_f (f_d - f_f) (as ``Run.u_f``)."""
    @property
    def u_p(self) -> float:
        """The position-law term G_p (theta_ref - theta) (as ``Run.u_p``)."""
    @property
    def u_v(self) -> float:
        """The velocity-law term (as ``Run.u_v``)."""
    @property
    def u_a(self) -> float:
        """The acceleration-law term (as ``Run.u_a``)."""
    @property
    def saturated(self) -> bool:
        """True when the command limits cut the command."""

@final
class Controller:
    """The scenario's controller (the one ``simulate`` runs), stepped one tick per ``update``."""

    def __new__(cls, scenario: Scenario) -> Controller:
        """The controller of ``scenario``; raises the ``ConfigError`` ``simulate`` raises."""
    def update(
        self,
        position: float,
        velocity: float,
        acceleration: float,
        force: float,
        f_d: float | None = None,
    ) -> Output:
        """One control period on the readings (sensor units); ``f_d`` None follows the
        scenario's reference at this tick (pulse included). A non-finite or out-of-range reading
        latches the fault (zero command); it never raises."""
    def reset(self) -> None:
        """Back to the initial state (free motion, tick 0), clearing a fault."""
    @property
    def mode(self) -> str:
        """The current mode's name."""
    @property
    def tick(self) -> int:
        """Ticks run since construction or reset."""
    @property
    def dt(self) -> float:
        """The control period, s."""
    @property
    def fault(self) -> dict[str, Any] | None:
        """The latched fault's event, or None."""
    @property
    def f_d(self) -> float:
        """The scenario's desired force at this tick."""
    @property
    def scenario(self) -> Scenario:
        """A copy of the scenario it was built from."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: Any) -> None: ...

@final
class Controllers:
    """``n`` copies of the scenario's controller stepped by one call on arrays of shape (n,),
    the GIL released; bit for bit ``n`` ``Controller``s."""

    def __new__(cls, scenario: Scenario, n: int) -> Controllers:
        """``n`` controllers of ``scenario`` (``NotPositiveError`` naming ``n`` for n < 1)."""
    def update(
        self,
        position: npt.ArrayLike,
        velocity: npt.ArrayLike,
        acceleration: npt.ArrayLike,
        force: npt.ArrayLike,
        f_d: float | npt.ArrayLike | None = None,
        *,
        out: _F64 | None = None,
    ) -> _F64:
        """One control period of every controller; returns the commands (into ``out`` when
        given). ``f_d`` None: each controller's scenario reference at its tick."""
    def reset(self, index: int | None = None) -> None:
        """Back to the initial state: every controller, or the one at ``index``."""
    @property
    def mode(self) -> npt.NDArray[np.uint8]:
        """Each controller's mode code (an index into ``MODES``)."""
    @property
    def tick(self) -> npt.NDArray[np.uint64]:
        """Each controller's tick."""
    @property
    def events(self) -> list[dict[str, Any]]:
        """The mode switches of the last ``update``, each with the controller's ``index``."""
    @property
    def dt(self) -> float:
        """The control period, s."""
    @property
    def scenario(self) -> Scenario:
        """A copy of the scenario they were built from."""
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, states: Any) -> None: ...

@final
class Measurement:
    """What the controller reads after a period: the four sensor signals, in sensor units."""

    def __new__(
        cls, position: float, velocity: float, acceleration: float, force: float
    ) -> Measurement: ...
    @property
    def position(self) -> float:
        """Joint angle from the encoder, rad."""
    @property
    def velocity(self) -> float:
        """Joint velocity from the tachometer, tachometer units."""
    @property
    def acceleration(self) -> float:
        """Joint acceleration from the tip accelerometer, accelerometer units."""
    @property
    def force(self) -> float:
        """Sensed force, force-sensor units."""
    def __reduce__(self) -> tuple[Any, tuple[float, float, float, float]]: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Truth:
    """What the plant really did at the end of the last period (not seen by the controller)."""

    @property
    def time(self) -> float:
        """Time, s."""
    @property
    def theta(self) -> float:
        """Joint angle, rad."""
    @property
    def omega(self) -> float:
        """Joint velocity, rad/s."""
    @property
    def alpha(self) -> float:
        """Joint acceleration, rad/s^2."""
    @property
    def x(self) -> float:
        """Tip penetration of the surface, m (negative: the gap)."""
    @property
    def f_e(self) -> float:
        """Reaction force of the surface, N."""
    @property
    def tau_a(self) -> float:
        """Applied torque after saturation over the last period, N m."""
    @property
    def in_contact(self) -> bool:
        """The tip on the contact side of the surface."""
    @property
    def a_tip(self) -> float:
        """The accelerometer's band-limited tip acceleration (before quantisation and noise)."""

@final
class Plant:
    """The scenario's plant (link, surface, sensors, actuator), one control period per ``step``."""

    def __new__(cls, scenario: Scenario) -> Plant:
        """The plant of ``scenario`` at its initial state; raises what ``simulate`` raises."""
    def measurement(self) -> Measurement:
        """The last measurement (the initial one before the first step)."""
    def step(self, command: float) -> Measurement:
        """One period with ``command`` held and the scenario's disturbance; returns the
        measurement at its end."""
    def reset(self) -> None:
        """Back to the initial state (the noise restarts from the seed)."""
    @property
    def truth(self) -> Truth:
        """The true state at the end of the last period."""
    @property
    def tick(self) -> int:
        """Periods stepped since construction or reset."""
    @property
    def dt(self) -> float:
        """The control period, s."""
    @property
    def scenario(self) -> Scenario:
        """A copy of the scenario it was built from."""

@final
class Sensors:
    """The scenario's sensor models (gains, encoder counts, accelerometer band and resolution,
    seeded noise), reading any true state as the built-in plant reads its own."""

    def __new__(cls, scenario: Scenario) -> Sensors:
        """The sensors of ``scenario``; raises what ``simulate`` raises."""
    def measure(
        self,
        theta: float,
        omega: float,
        alpha: float | npt.ArrayLike,
        f_e: float,
        *,
        a_tip: float | None = None,
    ) -> Measurement:
        """The reading of a true state, once per control tick in order. ``alpha``: the tick's
        joint acceleration, or samples evenly spaced over the period (the last at the tick) for
        the low-pass to run at their rate; ``a_tip``: the band-limited tip acceleration when the
        caller has it (the low-pass is then not used)."""
    def reset(self) -> None:
        """Back to the initial state: the noise from the seed, the low-pass from rest."""
    @property
    def scenario(self) -> Scenario:
        """A copy of the scenario it was built from."""
