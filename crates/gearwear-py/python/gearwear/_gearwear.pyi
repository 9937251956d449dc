"""Type stubs of the native module ``gearwear._gearwear`` (re-exported by ``gearwear``).

Units: lengths in mm, stiffness in N/m, angles in rad unless a name says ``_deg``; the
dynamics' quantities (load, omega, backlash, x, x') are the model's nondimensional ones.
"""

import os
from typing import Any, Callable, Literal, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
GPU_BACKEND: bool
"""Whether the WGSL/wgpu GPU backend is compiled into this build."""

F64Array = npt.NDArray[np.float64]
I64Array = npt.NDArray[np.int64]
PathLike = Union[str, "os.PathLike[str]"]
FourierLike = Union[PathLike, Mapping[str, Any]]
Model = Literal["study", "pairwise", "friction", "mdof", "planar", "linear"]

class Config:
    """gearwear's whole configuration, validated (the study's pair by default).

    ``Config()`` is the study's Table 1 pair and its light-load case; ``Config(toml)`` parses a
    TOML string; ``Config(path=FILE)`` reads a file; ``Config(dynamics={"load": 0.08})`` sets
    fields section by section. Bad input raises ``ValueError`` naming the key
    (``dynamics.load``), the value and the allowed range.
    """

    def __init__(
        self,
        toml: Optional[str] = None,
        *,
        path: Optional[PathLike] = None,
        **sections: Mapping[str, Any],
    ) -> None: ...
    def to_toml(self) -> str:
        """The whole configuration as TOML, one comment per field."""
    def to_dict(self) -> dict[str, Any]:
        """The whole configuration as a dict of sections."""

class Fourier(TypedDict):
    """A truncated Fourier series of ``k / K_m0`` over one mesh period (dimensionless)."""

    harmonics: int
    a0: float
    cos: F64Array  # shape (harmonics,)
    sin: F64Array  # shape (harmonics,)
    rms_error: float
    max_error: float

class StiffnessResult(TypedDict):
    """``gearwear stiffness --json`` with the curve as arrays (stiffness in N/m)."""

    wear_cycles: float
    wear_coefficient_m2_per_n: float
    contact_ratio: float
    mean_n_per_m: float
    min_n_per_m: float
    max_n_per_m: float
    reference_mean_n_per_m: float
    reduction_percent: float
    three_pair_fraction: float
    two_pair_fraction: float
    one_pair_fraction: float
    iso6336_mesh_n_per_m: float
    iso6336_single_n_per_mm_um: float
    pair_at_pitch_n_per_m: dict[str, Any]
    phase: F64Array  # shape (samples,), mesh periods in [0, 1)
    k_n_per_m: F64Array  # shape (samples,), N/m
    pairs: I64Array  # shape (samples,), pairs in contact
    fourier: Fourier

class ToothProfile(TypedDict):
    """One flank's wear along its active profile (arrays of one length)."""

    pressure_angle_rad: F64Array
    radius_mm: F64Array
    depth_um: F64Array

class WearSnapshot(TypedDict):
    cycles: float
    reduction_percent: float
    driving: ToothProfile
    driven: ToothProfile

class WearResult(TypedDict, total=False):
    wear_coefficient_m2_per_n: float
    history_cycles: F64Array  # shape (steps + 1,)
    history_reduction_percent: F64Array  # shape (steps + 1,), percent of K_m0
    snapshots: list[WearSnapshot]
    steps: int  # profile updates made (accepted steps of an adaptive run)
    verdict: str  # adaptive runs only: "local error per step within X % ..."
    duty_cycle_bins: list[dict[str, float]]  # with a [duty_cycle]: the CLI's duty_cycle.bins

class SimulateResult(TypedDict, total=False):
    """``gearwear simulate --json`` plus arrays; optional keys are absent where not computed."""

    format: str
    label: str  # "periodic-1", "quasi-periodic", "chaotic", "unresolved", "diverged"
    period: int
    lyapunov_per_period: float
    lyapunov_per_tau: float
    zero_one_k: float
    dominant_frequency_ratio: float
    floquet_multipliers: list[list[float]]
    floquet_moduli: list[float]
    peaks: list[dict[str, float]]
    reason: str
    poincare: F64Array  # shape (n, 2): [x, x'] once per mesh period, oldest first
    final_state: F64Array  # shape (state dimension,)
    parameters: dict[str, Any]
    convergence: dict[str, Any]
    series_mesh_periods: F64Array  # shape (m,), time in mesh periods
    series_x: F64Array  # shape (m,), x at those times
    spectrum_frequency_ratio: F64Array  # shape (k,), in units of w_h
    spectrum_amplitude: F64Array  # shape (k,), amplitude of x

class EnsembleResult(TypedDict):
    columns: dict[str, np.ndarray]  # trajectories.csv: id int64, numbers float64, class str
    summary: dict[str, Any]  # summary.json (the CLI's --json)
    run_id: str
    backend: Literal["cpu", "gpu"]
    warning: Optional[str]
    out: Optional[str]

def geometry(config: Optional[Config] = None) -> dict[str, Any]:
    """Geometry of the gear pair (``gearwear geometry --json``): radii in mm, angles in rad."""

def stiffness(
    config: Optional[Config] = None,
    *,
    wear_cycles: float = 0.0,
    samples: Optional[int] = None,
    harmonics: Optional[int] = None,
) -> StiffnessResult:
    """Mesh stiffness over one mesh period (N/m), optionally worn, with its Fourier fit."""

def wear(
    config: Optional[Config] = None,
    *,
    cycles: Optional[float] = None,
    steps: Optional[int] = None,
    wear_tol: Optional[float] = None,
    report_at: Optional[Sequence[float]] = None,
) -> WearResult:
    """Archard wear of both profiles over load cycles and the stiffness reduction: adaptive
    steps (``wear_tol``, default 0.01, as ``gearwear wear``) or ``steps`` uniform updates."""

def wear_dynamic_duty(
    config: Optional[Config] = None,
    *,
    cycles: Optional[float] = None,
    load: Optional[float] = None,
    steps_per_period: Optional[int] = None,
    periods: Optional[int] = None,
    transient: Optional[int] = None,
    series_periods: int = 240,
    wear_tol: Optional[float] = None,
    regime_resolution: Optional[float] = None,
    check_convergence: bool = False,
    equivalent_torque: bool = False,
    exact_every: int = 10,
) -> dict[str, Any]:
    """The wear-dynamics loop over the config's ``[duty_cycle]`` (``gearwear wear --dynamic``
    with a duty cycle): every bin's dynamics at every adaptive wear step; the dict of the CLI's
    ``--json`` (``bins`` with ``steps``, ``transitions``, ``final_class``; ``profiles``,
    ``adaptive``, ``parameters``). ``ValueError`` without a ``[duty_cycle]``."""

def runup(
    config: Optional[Config] = None,
    *,
    from_rpm: Optional[float] = None,
    to_rpm: Optional[float] = None,
    over: Optional[float] = None,
    over_periods: Optional[float] = None,
    profile: Optional[PathLike] = None,
    direction: str = "both",
    model: Optional[str] = None,
    load: Optional[float] = None,
    wear_cycles: float = 0.0,
    settle_periods: int = 200,
    window_periods: int = 10,
    hop_periods: int = 2,
    table_oversample: int = 8,
    stationary: int = 41,
    check_convergence: bool = False,
) -> dict[str, Any]:
    """Run-up and coast-down through the resonances (``gearwear runup``): the dict of the
    CLI's ``--json``, each ramp with ``per_window`` added (float64 arrays per window, the columns
    of ``runup.csv``); ``check_convergence`` adds each ramp's step check at 2S."""

def contact(
    config: Optional[Config] = None,
    *,
    torque_nm: Optional[float] = None,
    wear_cycles: float = 0.0,
    samples: Optional[int] = None,
) -> dict[str, Any]:
    """Loaded tooth contact over a mesh period (``gearwear contact``): STE (um), pair loads (N),
    effective stiffness (N/m), Hertz pressure (MPa); per-position lists as numpy arrays."""

def simulate(
    config: Optional[Config] = None,
    *,
    load: Optional[float] = None,
    wear_cycles: Optional[float] = None,
    omega: Optional[float] = None,
    damping: Optional[float] = None,
    backlash: Optional[float] = None,
    fh: Optional[float] = None,
    psi: Optional[float] = None,
    x0: Optional[float] = None,
    v0: Optional[float] = None,
    periods: Optional[int] = None,
    transient: Optional[int] = None,
    steps_per_period: Optional[int] = None,
    harmonics: Optional[int] = None,
    stiffness: Optional[FourierLike] = None,
    model: Optional[Model] = None,
    check_convergence: bool = False,
) -> SimulateResult:
    """One trajectory (CPU, f64, RK4), analysed and classified (``gearwear simulate``)."""

def ensemble(
    config: Optional[Config] = None,
    *,
    sweep: Sequence[str] = ...,
    sample: Sequence[str] = ...,
    trajectories: Optional[int] = None,
    seed: int = 0,
    load: Optional[float] = None,
    damping: Optional[float] = None,
    fh: Optional[float] = None,
    omega: Optional[float] = None,
    backlash: Optional[float] = None,
    x0: Optional[float] = None,
    v0: Optional[float] = None,
    psi: Optional[float] = None,
    wear_cycles: Optional[float] = None,
    wear_coefficient: Optional[float] = None,
    periods: Optional[int] = None,
    transient: Optional[int] = None,
    steps_per_period: Optional[int] = None,
    stiffness: Optional[FourierLike] = None,
    model: Optional[Model] = None,
    backend: Literal["cpu", "gpu", "auto"] = "auto",
    adapter: Optional[str] = None,
    precision: Optional[Literal["f32", "f64"]] = None,
    out: Optional[PathLike] = None,
    resume: bool = False,
    batch_size: Optional[int] = None,
    progress: Optional[Callable[[int, int], object]] = None,
) -> EnsembleResult:
    """A sweep or Monte Carlo ensemble on the CPU or a GPU (``gearwear ensemble``)."""

def classify(
    points: Union[npt.ArrayLike, Sequence[Sequence[float]]],
    *,
    series: Optional[Sequence[float]] = None,
    samples_per_period: int = 16,
    lyapunov_per_period: Optional[float] = None,
    lyapunov_periods: Optional[int] = None,
    omega: float = 1.0,
    precision: Literal["f32", "f64"] = "f64",
) -> dict[str, Any]:
    """Classify your own Poincaré points ``[x, x']`` by gearwear's rules.

    Returns a dict with ``class`` ("periodic", "quasi-periodic", "chaotic", "unresolved"),
    ``label``, ``period``, ``lyapunov_per_period``, ``lyapunov_per_tau``, ``zero_one_k``,
    ``dominant_frequency_ratio`` (None where not computed) and ``reason``.
    """

def version_info() -> str:
    """``gearwear --version``: version, GPU backend, output format versions."""
