"""Type stub of the compiled kernel ``mothbem._core`` (rust/src/bindings.rs).

Checked against the module by ``python -m mypy.stubtest mothbem._core``. The result dicts are
described by TypedDicts that exist only here (their names start with ``_``).
"""

from typing import Final, TypedDict, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DEFAULT_CONSTANTS",
    "MAX_BATCH",
    "MAX_BATCH_SAMPLES",
    "MAX_SAMPLES",
    "MAX_STRIPS",
    "MAX_STRIP_SAMPLES",
    "Model",
    "StripTable",
    "TrimProblem",
    "_panic_for_test",
    "body_width",
    "evaluate_batch",
    "evaluate_batch_states",
    "evaluate_fourier",
    "evaluate_states",
    "mean_jacobian",
    "num_threads",
    "rotation_wb",
    "sample_fourier",
    "sample_loads",
    "simd_level",
    "simd_levels",
    "strip_forces",
    "term_forces",
]

_F64 = NDArray[np.float64]

#: The kernel's default constants: rho, mu, g, rho_body, k_induced (SI units).
DEFAULT_CONSTANTS: Final[dict[str, float]]
#: Samples per wingstroke (Fourier sampling or sampled states).
MAX_SAMPLES: Final[int]
#: Blade-element strips of one wing.
MAX_STRIPS: Final[int]
#: Parameter sets in one batch.
MAX_BATCH: Final[int]
#: Samples x strips of one per-strip force evaluation.
MAX_STRIP_SAMPLES: Final[int]
#: Samples of all items together of one batch of sampled states.
MAX_BATCH_SAMPLES: Final[int]

@final
class StripTable:
    """A validated blade-element strip table (radii, chords, LE-to-axis distances, widths; m)."""

    def __new__(cls, r: _F64, c: _F64, e: _F64, dr: _F64) -> StripTable: ...
    @property
    def n_strips(self) -> int: ...
    @property
    def area(self) -> float: ...
    @property
    def length(self) -> float: ...
    @property
    def r2(self) -> float: ...

@final
class Model:
    """Strips, body, constants, model switches and coefficient set, validated once.

    ``lift``, ``drag``: six coefficients of the basis ``sin a cos a, sin^2 a cos a, sin^3 a,
    1, sin(w a), cos(w a)`` (default the SI's Manduca polars); ``wagner``: the Wagner delay's
    time-scale factor, or None for no delay.
    """

    def __new__(
        cls,
        strips: StripTable,
        *,
        mass: float,
        wing_mass: float,
        length: float,
        hinge_x: float,
        hinge_z: float,
        rho: float,
        mu: float,
        g: float,
        rho_body: float,
        k_induced: float,
        added_mass: str,
        pitch_rate: str,
        spanwise_flow: str,
        lift: list[float] | None = None,
        lift_w: float = 2.0,
        drag: list[float] | None = None,
        drag_w: float = 2.0,
        rotational: float = 1.0,
        added_mass_translational: float = 1.0,
        added_mass_pitch: float = 1.0,
        rotational_drag: float = 0.0,
        wagner: float | None = None,
    ) -> Model: ...
    @property
    def n_strips(self) -> int: ...
    @property
    def fast_polars(self) -> bool: ...

@final
class TrimProblem:
    """A trim search's residual problem held in the kernel (``Problem.held``): the model,
    start table, parameter layout, bounds and directions; residuals and exact Jacobians from
    normalised free parameters, one call each."""

    def __new__(
        cls,
        model: Model,
        table0: _F64,
        pp0: _F64,
        mean_index: list[int],
        pp_index: list[int],
        scalar_index: list[int],
        start: _F64,
        free: list[int],
        lo: _F64,
        hi: _F64,
        weight: float,
        r2: float,
        body_drag: bool,
        inertial: bool,
        n_samples: int,
        jacobian_samples: int,
        dcoeffs: _F64,
        dn: _F64,
        dbeta_r: _F64,
        dk_l: _F64,
        dk_d: _F64,
    ) -> TrimProblem: ...
    def residuals(self, x: _F64, parallel: bool = False) -> _F64: ...
    def jacobian(self, x: _F64, parallel: bool = False) -> tuple[_F64, bool]: ...
    @property
    def size(self) -> int: ...

class _Summary(TypedDict):
    force_mean: _F64
    moment_mean: _F64
    force_translational: _F64
    force_rotational: _F64
    force_added_mass: _F64
    moment_translational: _F64
    moment_rotational: _F64
    moment_added_mass: _F64
    inertial_force: _F64
    body_drag: _F64
    inertial_power: float
    mean_abs_inertial_power: float
    parasite: float
    profile: float
    induced: float
    total: float
    induced_speed_hover: float
    induced_speed: float
    reynolds: float
    cd_profile: float
    profile_lift: float
    mean_speed_r2: float
    phi_pp: float
    beta_mean: float
    body_speed: float
    induced_defined: bool

class _Series(TypedDict):
    force: _F64
    moment: _F64
    force_translational: _F64
    force_rotational: _F64
    force_added_mass: _F64
    moment_translational: _F64
    moment_rotational: _F64
    moment_added_mass: _F64
    inertial_force: _F64
    body_drag: _F64
    inertial_power: _F64
    profile_power: _F64
    parasite_power: _F64
    chi_e: _F64
    speed_r2: _F64
    alpha_e_r2: _F64

class _Evaluation(_Summary):
    series: _Series

class _StripForces(TypedDict):
    lift: _F64
    drag: _F64
    rotational: _F64
    added_mass: _F64
    alpha_e: _F64

class _TermForces(TypedDict):
    names: list[str]
    values: _F64
    force: _F64
    moment: _F64
    wagner_dscale: _F64

class _MeanJacobian(TypedDict):
    outputs: list[str]
    values: _F64
    jacobian: _F64

class _BatchMeans(TypedDict):
    force_mean: _F64
    moment_mean: _F64
    inertial_force_mean: _F64
    body_drag_mean: _F64
    profile: _F64
    induced: _F64
    parasite: _F64
    total: _F64
    mean_abs_inertial_power: _F64
    induced_defined: NDArray[np.bool_]

def sample_fourier(coeffs: _F64, n: float, beta_r: float, n_samples: int) -> _F64: ...
def evaluate_fourier(
    model: Model,
    coeffs: _F64,
    n: float,
    beta_r: float,
    k_l: float,
    k_d: float,
    n_samples: int,
    with_power: bool = True,
) -> _Evaluation: ...
def evaluate_states(
    model: Model,
    states: _F64,
    period: float,
    beta_r: float,
    k_l: float,
    k_d: float,
    with_power: bool = True,
) -> _Evaluation: ...
def term_forces(
    model: Model, states: _F64, period: float, beta_r: float, k_l: float, k_d: float
) -> _TermForces: ...
def mean_jacobian(
    model: Model,
    coeffs: _F64,
    n: float,
    beta_r: float,
    k_l: float,
    k_d: float,
    dcoeffs: _F64,
    dn: _F64,
    dbeta_r: _F64,
    dk_l: _F64,
    dk_d: _F64,
    n_samples: int,
    with_power: bool,
    parallel: bool,
    body: _F64 | None = None,
    dbody: _F64 | None = None,
) -> _MeanJacobian: ...
def sample_loads(
    model: Model,
    states: _F64,
    period: float,
    beta_r: float,
    k_l: float,
    k_d: float,
    body: _F64,
) -> dict[str, _F64]: ...
def evaluate_batch_states(
    model: Model,
    states: list[_F64],
    period: _F64,
    beta_r: _F64,
    k_l: _F64,
    k_d: _F64,
    with_power: bool,
) -> _BatchMeans: ...
def strip_forces(
    model: Model, states: _F64, period: float, beta_r: float, k_l: float, k_d: float
) -> _StripForces: ...
def evaluate_batch(
    model: Model,
    coeffs: _F64,
    n: _F64,
    beta_r: _F64,
    k_l: _F64,
    k_d: _F64,
    n_samples: int,
    with_power: bool,
) -> _BatchMeans: ...
def rotation_wb(beta_r: float, beta: float, phi: float, theta: float) -> _F64: ...
def body_width(body_mass: float, length: float, rho_body: float) -> float: ...
def num_threads() -> int: ...
def simd_levels() -> list[str]:
    """The vector instruction sets the kernel can use on this CPU, narrowest first."""

def simd_level() -> str:
    """The one it uses in this process (the widest, capped by ``MOTHBEM_SIMD``)."""

def _panic_for_test(message: str) -> None: ...
