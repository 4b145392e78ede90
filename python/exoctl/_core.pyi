"""Type stubs of the Rust extension module ``exoctl._core`` (see crates/exo-py)."""

from typing import Any, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "GaitReference",
    "InvalidArgumentError",
    "PdGravity",
    "SeaLeg",
    "__version__",
    "closed_loop_jacobian",
    "jerk_index",
    "mse",
    "peak_error",
    "peak_power",
    "peak_torque",
    "phase_lag_deg",
    "simulate",
]

__version__: str

class InvalidArgumentError(ValueError): ...

@final
class SeaLeg:
    def __new__(cls, **overrides: Any) -> SeaLeg: ...
    @staticmethod
    def paper(human: bool = False) -> SeaLeg: ...
    @property
    def params(self) -> dict[str, Any]: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def input_dim(self) -> int: ...
    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]: ...
    def gravity(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def derivative(self, x: ArrayLike, tau: ArrayLike, t: float = 0.0) -> NDArray[np.float64]: ...
    def energy(self, x: ArrayLike) -> float: ...
    def state_on(self, q: ArrayLike, qd: ArrayLike | None = None) -> NDArray[np.float64]: ...
    def spring_torque(self, x: ArrayLike) -> NDArray[np.float64]: ...

@final
class GaitReference:
    def __new__(
        cls,
        period: float = 6.2,
        harmonics: int = 6,
        amplitude_scale: float = 1.0,
        convention: str = "horizontal",
    ) -> GaitReference: ...
    @staticmethod
    def paper(convention: str = "horizontal") -> GaitReference: ...
    @staticmethod
    def fourier(
        period: float, offset: ArrayLike, cos: ArrayLike, sin: ArrayLike
    ) -> GaitReference: ...
    @property
    def period(self) -> float: ...
    @property
    def harmonics(self) -> int: ...
    @property
    def offset(self) -> NDArray[np.float64]: ...
    @property
    def cos(self) -> NDArray[np.float64]: ...
    @property
    def sin(self) -> NDArray[np.float64]: ...
    def sample(self, t: ArrayLike) -> dict[str, NDArray[np.float64]]: ...

@final
class PdGravity:
    def __new__(
        cls,
        kp: ArrayLike,
        kd: ArrayLike,
        motor_damping: ArrayLike | None = None,
        model: SeaLeg | None = None,
        tau_max: float = 50.0,
    ) -> PdGravity: ...
    @staticmethod
    def paper() -> PdGravity: ...
    @property
    def kp(self) -> NDArray[np.float64]: ...
    @property
    def kd(self) -> NDArray[np.float64]: ...
    @property
    def motor_damping(self) -> NDArray[np.float64]: ...
    @property
    def tau_max(self) -> NDArray[np.float64]: ...
    @property
    def model(self) -> SeaLeg: ...
    def step(self, t: float, y: ArrayLike, reference: ArrayLike) -> NDArray[np.float64]: ...
    def reset(self) -> None: ...

def simulate(
    plant: SeaLeg,
    controller: Any,
    reference: GaitReference,
    duration: float,
    dt: float,
    control_period: float | None = None,
    x0: ArrayLike | None = None,
    u_limit: ArrayLike | None = None,
    log_every: int = 1,
    t0: float = 0.0,
) -> dict[str, Any]: ...
def closed_loop_jacobian(
    plant: SeaLeg,
    controller: Any,
    reference: GaitReference,
    t: float = 0.0,
    x: ArrayLike | None = None,
    u_limit: ArrayLike | None = None,
) -> NDArray[np.float64]: ...
def mse(reference: ArrayLike, actual: ArrayLike) -> float: ...
def peak_error(reference: ArrayLike, actual: ArrayLike) -> float: ...
def jerk_index(dt: float, q: ArrayLike) -> float: ...
def peak_torque(tau: ArrayLike) -> float: ...
def peak_power(tau: ArrayLike, omega: ArrayLike) -> float: ...
def phase_lag_deg(
    dt: float,
    reference: ArrayLike,
    actual: ArrayLike,
    period: float,
    max_lag: float | None = None,
) -> float: ...
