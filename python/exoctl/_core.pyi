"""Type stubs of the Rust extension module ``exoctl._core`` (see crates/exo-py)."""

import os
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Generic, Literal, TypedDict, TypeVar, final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Required, Self, Unpack, disjoint_base

__all__ = [
    "ARM_Q0",
    "AdmittanceLoop",
    "AllocationLog",
    "AllocationStatus",
    "AllocationStep",
    "ArmLink",
    "ArmPdGravity",
    "ArmRun",
    "BacksteppingSuperTwisting",
    "CASCADE_LAWS",
    "ChainLaw",
    "ChainRun",
    "CtSmc",
    "CtSuperTwisting",
    "GainProblem",
    "GaitReference",
    "HRI_START_POSE",
    "HumanSegments",
    "HriRun",
    "HybridSitToStand",
    "InteractionController",
    "InvalidArgumentError",
    "LAWS",
    "MotorReference",
    "MpcAllocator",
    "NnIlc",
    "NonFiniteError",
    "OutOfRangeError",
    "PdGravity",
    "Pid",
    "PiecewiseReference",
    "PpcStatus",
    "PrescribedPerformance",
    "QpData",
    "RunOutcome",
    "RunStatus",
    "SeaChain",
    "SeaLeg",
    "SeaLegParams",
    "SeaLegRun",
    "SerialArm",
    "SerialArmParams",
    "ShapeError",
    "SitToStandRun",
    "SolverError",
    "Swarm",
    "TestCondition",
    "TooLargeError",
    "UnknownKeywordError",
    "__version__",
    "allocation_defaults",
    "closed_loop_jacobian",
    "default_limits",
    "emg_stiffness",
    "get_limits",
    "hri_default_params",
    "hri_start_point",
    "jerk_index",
    "mse",
    "paper001_window_cost",
    "peak_error",
    "peak_power",
    "peak_torque",
    "phase_lag_deg",
    "process_emg",
    "request_interrupt",
    "set_limits",
    "simulate",
    "simulate_arm",
    "simulate_chain",
    "simulate_batch",
    "simulate_hri",
    "simulate_hri_batch",
    "simulate_sit_to_stand",
    "sit_to_stand_defaults",
    "swarm_defaults",
    "synthesize_emg",
    "time_hri_step",
]

__version__: str

class InvalidArgumentError(ValueError): ...
class ShapeError(InvalidArgumentError): ...
class NonFiniteError(InvalidArgumentError): ...
class OutOfRangeError(InvalidArgumentError): ...
class TooLargeError(OutOfRangeError): ...
class SolverError(RuntimeError): ...
class UnknownKeywordError(InvalidArgumentError, TypeError): ...

class _Named:
    """A status that compares equal to its name and hashes like it."""

    @property
    def value(self) -> str: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...

@final
class RunStatus(_Named):
    """How a run ended: the most severe check that failed, or ``COMPLETED``. Compares equal to
    its name (``RunStatus.COMPLETED == "completed"``) and hashes like it.

    ``COMPLETED``: the full duration was simulated and no check failed; ``DIVERGED``: the
    state became non-finite; ``LEFT_ENVELOPE``: the state left the plausible envelope (or the
    step lies outside the stable region); ``LOST_TRACKING``: a tracking error exceeded its
    bound; ``SATURATED``: a command sat at its limit for more than the allowed share of the
    samples."""

    COMPLETED: RunStatus
    DIVERGED: RunStatus
    LEFT_ENVELOPE: RunStatus
    LOST_TRACKING: RunStatus
    SATURATED: RunStatus

@final
class RunOutcome:
    """How a run ended, typed: ``status`` (the most severe condition that held,
    ``COMPLETED`` if none), ``status_at`` (when it first held, s; ``None`` if completed),
    ``diverged_at`` (when the state first became non-finite, s; ``None`` if it never did) and
    ``events`` (every condition that held with the time it first held, most severe first)."""

    @property
    def status(self) -> RunStatus: ...
    @property
    def status_at(self) -> float | None: ...
    @property
    def diverged_at(self) -> float | None: ...
    @property
    def events(self) -> list[tuple[RunStatus, float]]: ...

class _Run:
    """What the engines' runs share: the log (times ``t`` (n,), states ``x`` (n, N), applied
    inputs ``u`` (n, M)), how the run ended (``outcome``) and the run's control samples (those
    with a command at its limit, and all)."""

    @property
    def t(self) -> NDArray[np.float64]: ...
    @property
    def x(self) -> NDArray[np.float64]: ...
    @property
    def u(self) -> NDArray[np.float64]: ...
    @property
    def outcome(self) -> RunOutcome: ...
    @property
    def saturated_samples(self) -> int: ...
    @property
    def control_samples(self) -> int: ...

@final
class SeaLegRun(_Run):
    """One run of the SEA leg, as logged by the engine every ``log_every`` steps: times ``t``
    (n,), plant states ``x`` (n, 8), the law's internal states ``xc`` (n, NC; continuous and
    two-rate runs, else (n, 0)), the applied (saturated) torque ``u`` (n, 2), how the run
    ended (``outcome``) and its counts. The reference is not logged (sample it at ``t``)."""

    @property
    def xc(self) -> NDArray[np.float64]: ...
    @property
    def steps(self) -> int: ...
    @property
    def integrator(self) -> str: ...

class _ConditionParams(TypedDict):
    name: str
    mass_scale: float
    link_damping: float
    control_period: float | None
    counts_per_rev: float | None
    angle_noise_std: float
    seed: int
    inner_loop: str

@final
class TestCondition:
    """Paper 001's test condition (``papers::p001::Condition``: presets, defaults, rules);
    :class:`exoctl.conditions.Condition` delegates to it. Every setting is a keyword (the
    ideal condition's by default), checked under its own name."""

    PRESETS: list[str]
    def __new__(
        cls,
        name: str,
        *,
        mass_scale: float = 1.0,
        link_damping: float = 0.0,
        control_period: float | None = None,
        counts_per_rev: float | None = None,
        angle_noise_std: float = 0.0,
        seed: int = 42,
        inner_loop: str = "sampled",
    ) -> TestCondition: ...
    @staticmethod
    def preset(name: str) -> TestCondition:
        """A preset by name (``PRESETS``)."""
    @property
    def name(self) -> str: ...
    def params(self) -> _ConditionParams:
        """Every setting by keyword (what ``TestCondition(**params)`` rebuilds)."""
    def plant(self, base: SeaLeg) -> SeaLeg:
        """The plant under this condition, built from ``base``."""
    def sensor(self) -> _Sensor | None:
        """The encoder settings ``simulate`` takes, or ``None`` for perfect measurement."""

def set_limits(**limits: int) -> dict[str, int]: ...
def get_limits() -> dict[str, int]: ...
def default_limits() -> dict[str, int]: ...

_V = TypeVar("_V")

class _Keywords(Generic[_V]):
    """Parameters as a read-only mapping by keyword (``keys()``, ``p[name]``, ``dict(p)``),
    which the owner's constructor takes back as keyword arguments."""

    def keys(self) -> list[str]: ...
    def values(self) -> list[_V]: ...
    def items(self) -> list[tuple[str, _V]]: ...
    def __getitem__(self, key: str, /) -> _V: ...
    def __contains__(self, key: object, /) -> bool: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...

@final
class HumanSegments(_Keywords[float]):
    """The human's segment parameters of ``SeaLeg(human=...)`` (Table 3, De Leva geometry);
    attributes, and a mapping (``keys()``, ``h["thigh_mass"]``, ``dict(h)``) that ``human=``
    accepts."""

    @property
    def thigh_mass(self) -> float: ...
    @property
    def shank_mass(self) -> float: ...
    @property
    def foot_mass(self) -> float: ...
    @property
    def thigh_com_fraction(self) -> float: ...
    @property
    def thigh_gyration_fraction(self) -> float: ...
    @property
    def shank_com_fraction(self) -> float: ...
    @property
    def shank_gyration_fraction(self) -> float: ...
    @property
    def mass_scale(self) -> float: ...

@final
class SeaLegParams(_Keywords[Any]):
    """``SeaLeg.params``: Table 2's parameters as attributes (pairs as ``(hip, knee)``
    tuples), and a mapping (``keys()``, ``p["m1"]``, ``dict(p)``) that ``SeaLeg(**p)``
    accepts."""

    @property
    def m1(self) -> float: ...
    @property
    def m2(self) -> float: ...
    @property
    def lc1(self) -> float: ...
    @property
    def lc2(self) -> float: ...
    @property
    def l1(self) -> float: ...
    @property
    def l2(self) -> float: ...
    @property
    def i1(self) -> float: ...
    @property
    def i2(self) -> float: ...
    @property
    def j(self) -> tuple[float, float]: ...
    @property
    def b(self) -> tuple[float, float]: ...
    @property
    def k(self) -> tuple[float, float]: ...
    @property
    def gravity(self) -> float: ...
    @property
    def link_damping(self) -> tuple[float, float]: ...
    @property
    def tau_rated(self) -> float: ...
    @property
    def human(self) -> HumanSegments | None: ...

@final
class SeaLeg:
    """The 2-DOF exoskeleton leg with series elastic actuators of paper 001, eq. (1)-(4).

    Keyword overrides of Table 2's parameters: m1, m2, lc1, lc2, l1, l2, i1, i2 (scalars),
    j, b, k, link_damping (a scalar or a pair, hip first), gravity, tau_rated, and human
    (None, True for Table 3's segments with De Leva geometry, or a dict of segment
    parameters). Parameters more than a factor 1e4 from the preset (gravity outside
    [0, 1e3] m/s^2) are refused unless ``unchecked=True``. State: ``[q_e (2), q_e' (2),
    q_m (2), q_m' (2)]``, hip first."""
    def __new__(cls, unchecked: bool = False, **overrides: Any) -> SeaLeg: ...
    @staticmethod
    def paper(human: bool = False) -> SeaLeg:
        """Table 2's parameters (human segments optional: ``SeaLeg.paper(human=True)``)."""
    @property
    def params(self) -> SeaLegParams:
        """The parameters (a :class:`SeaLegParams`, a mapping that ``SeaLeg(**params)``
        accepts)."""
    @property
    def state_dim(self) -> int:
        """Number of states (8)."""
    @property
    def input_dim(self) -> int:
        """Number of inputs (2)."""
    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """The inertia matrix M(q_e), eq. (2), shape (2, 2)."""
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """The Coriolis and centrifugal matrix C(q_e, q_e'), eq. (3), shape (2, 2)."""
    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """The gravity vector g(q_e), eq. (4), shape (2,)."""
    def derivative(self, x: ArrayLike, tau: ArrayLike, t: float = 0.0) -> NDArray[np.float64]:
        """The state derivative f(t, x, tau), eq. (1), shape (8,)."""
    def energy(self, x: ArrayLike) -> float:
        """Total mechanical energy of a state (link and motor kinetic, spring, gravity)."""
    def state_on(self, q: ArrayLike, qd: ArrayLike | None = None) -> NDArray[np.float64]:
        """A state with links at (q, qd) and the springs deflected to hold them against
        gravity."""
    def spring_torque(self, x: ArrayLike) -> NDArray[np.float64]:
        """Spring torque K (q_m - q_e) for a state, shape (2,)."""

@final
class ArmLink:
    """One link of a :class:`SerialArm`: modified DH parameters (``None`` for a joint given
    by a placement: a URDF's or a converted standard-DH table's), mass properties."""

    @property
    def a(self) -> float | None:
        """``a_i`` of the modified DH convention (along the previous frame's x), m."""
    @property
    def alpha(self) -> float | None:
        """``alpha_i`` (about the previous frame's x), rad."""
    @property
    def d(self) -> float | None:
        """``d_i`` (along the new z), m."""
    @property
    def offset(self) -> float | None:
        """Constant joint-angle offset, rad (joint angle ``q_i + offset``)."""
    @property
    def mass(self) -> float:
        """Mass, kg."""
    @property
    def com(self) -> NDArray[np.float64]:
        """(3,) centre of mass in the link frame, m."""
    @property
    def inertia(self) -> NDArray[np.float64]:
        """(3, 3) inertia about the centre of mass, in the link frame, kg m^2."""
    def __getitem__(self, key: str, /) -> float | NDArray[np.float64] | None: ...

@final
class SeaChain:
    """Series elastic actuators on an :class:`SerialArm` of 1 to 7 joints: paper 001's eq. (1)
    for any chain, ``M(q) q'' + C q' + g(q) + D q' = K (q_m - q)`` on the links and
    ``J q_m'' + B q_m' + K (q_m - q) = tau`` on the motors. Each actuator setting is a scalar
    (every joint) or one value per joint: ``stiffness`` ``K`` (N m/rad, positive),
    ``motor_inertia`` ``J`` (kg m^2, positive), ``torque_limit`` (N m, positive, the limit the
    laws default to), ``motor_damping`` ``B`` and ``link_damping`` ``D`` (N m s/rad, default 0).
    The arm's own joint friction acts as well. State ``[q, qd, q_m, qd_m]`` (4 dof,); input:
    the motor torques (dof,). :class:`SeaLeg` is paper 001's closed-form two-joint instance."""

    def __new__(
        cls,
        arm: SerialArm,
        *,
        stiffness: ArrayLike,
        motor_inertia: ArrayLike,
        torque_limit: ArrayLike,
        motor_damping: ArrayLike | None = None,
        link_damping: ArrayLike | None = None,
    ) -> SeaChain: ...
    @property
    def arm(self) -> SerialArm: ...
    @property
    def dof(self) -> int: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def actuators(self) -> dict[str, NDArray[np.float64]]:
        """``stiffness``, ``motor_inertia``, ``motor_damping``, ``link_damping`` and
        ``torque_limit``, each (dof,)."""
    def derivative(self, x: ArrayLike, tau: ArrayLike, t: float = 0.0) -> NDArray[np.float64]: ...
    def state_on(self, q: ArrayLike, qd: ArrayLike | None = None) -> NDArray[np.float64]:
        """Links at ``(q, qd)``, motors wound so that the springs hold the links against
        gravity (``q_m = q + K^-1 g(q)``), ``qd_m = qd``."""
    def spring_torque(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def link_acceleration(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def energy(self, x: ArrayLike) -> float: ...

@final
class ChainLaw:
    """A law for a :class:`SeaChain` of any size, sampled for a device loop: PD with gravity
    compensation (paper 001's eq. (5), plus the optional motor-side damping
    ``-motor_damping (qd_m - qd_des)``) or PID (eq. (11)-(12), with conditional-integration
    anti-windup). Each gain is a scalar (every joint) or one value per joint; ``tau_max``
    defaults to the chain's ``torque_limit``. ``step(t, y, reference)``: ``y = [q, qd, q_m,
    qd_m]`` (4 dof,), ``reference`` rows ``q, qd, ...`` (1 to 5 rows of dof); returns the motor
    torques (dof,). The internal states advance by forward Euler between calls; allocation-free
    in the core. Link-side derivative gains destabilise the motor-spring mode above
    ``kd ~ (B + motor_damping) I / J`` (link inertia I, motor inertia J): give the motors
    damping.

    The cascades (``ct_smc``, ``ct_super_twisting``, ``backstepping_super_twisting``) are paper
    001's laws with per-joint gains on the chain's own model: the outer stage gives the value
    of ``q_m^des = q + K^-1 u``, whose derivatives come from a command filter (default: order
    2 at 1000 rad/s, for a 1 kHz loop) or Levant's differentiator (``motor_reference="levant"``
    with ``reference_order`` and ``lipschitz``); ``"analytic"`` is refused (it needs the link
    model on Taylor jets, which paper 001's leg laws have). The filter's lag times the spring
    stiffness is torque error: a faster loop takes a faster filter (forward Euler in a sampled
    loop is stable for ``bandwidth * period < 2`` and does not ring up to 1).
    ``discretisation="implicit"`` (with ``period``, default 1 ms) solves the super-twisting
    terms by backward Euler. In :func:`simulate_chain` a cascade starts with its motors on its
    virtual reference."""

    @staticmethod
    def pd_gravity(
        chain: SeaChain,
        *,
        kp: ArrayLike,
        kd: ArrayLike,
        motor_damping: ArrayLike | None = None,
        tau_max: ArrayLike | None = None,
    ) -> ChainLaw: ...
    @staticmethod
    def pid(
        chain: SeaChain,
        *,
        kp: ArrayLike,
        ki: ArrayLike,
        kd: ArrayLike,
        tau_max: ArrayLike | None = None,
    ) -> ChainLaw: ...
    @staticmethod
    def ct_smc(
        chain: SeaChain,
        *,
        k: ArrayLike,
        lambda_: ArrayLike,
        kp_motor: ArrayLike,
        kv_motor: ArrayLike,
        phi: float | None = None,
        tau_max: ArrayLike | None = None,
        motor_reference: str | None = None,
        reference_order: int | None = None,
        bandwidth: float | None = None,
        lipschitz: float | None = None,
    ) -> ChainLaw:
        """CT-SMC, eq. (17)-(26): ``u = M (q_des'' - Lambda e' - k sat(s / phi)) + C q' + g``,
        ``s = e' + Lambda e``, ``e = q - q_des``; motor loop ``tau = J q_m^des'' - Kv e_m' -
        Kp e_m + B q_m' + K (q_m - q)``. ``phi``: one boundary layer, rad/s (default 0.01)."""
    @staticmethod
    def ct_super_twisting(
        chain: SeaChain,
        *,
        k1: ArrayLike,
        k2: ArrayLike,
        lambda_: ArrayLike,
        kp_motor: ArrayLike,
        kv_motor: ArrayLike,
        tau_max: ArrayLike | None = None,
        motor_reference: str | None = None,
        reference_order: int | None = None,
        bandwidth: float | None = None,
        lipschitz: float | None = None,
        discretisation: str | None = None,
        period: float | None = None,
    ) -> ChainLaw:
        """CT-ST-SMC, eq. (27)-(33): ``v = -k1 |s|^(1/2) sign(s) + z``, ``z' = -k2 sign(s)`` in
        place of CT-SMC's switching term; the same motor loop."""
    @staticmethod
    def backstepping_super_twisting(
        chain: SeaChain,
        *,
        kd: ArrayLike,
        lambda_: ArrayLike,
        k1: ArrayLike,
        k2: ArrayLike,
        tau_max: ArrayLike | None = None,
        motor_reference: str | None = None,
        reference_order: int | None = None,
        bandwidth: float | None = None,
        lipschitz: float | None = None,
        discretisation: str | None = None,
        period: float | None = None,
    ) -> ChainLaw:
        """BS-ST-SMC, eq. (34)-(49): ``q_m^des = q + K^-1 [M V' + C(q, q') V + g - Kd r]``,
        ``V = q_des' - Lambda e``, ``r = q' - V``; the super-twisting motor loop on ``s = e_m' +
        e_m``. ``k1``, ``k2`` are controller gains, not springs."""
    @property
    def motor_reference(self) -> MotorReference | None:
        """A cascade's realisation of ``q_m^des'``, ``q_m^des''`` (``None`` for PD+G, PID)."""
    @property
    def discretisation(self) -> Literal["explicit", "implicit"] | None:
        """A cascade's discretisation of its super-twisting terms (``None`` for PD+G, PID)."""
    @property
    def kind(
        self,
    ) -> Literal[
        "pd_gravity", "pid", "ct_smc", "ct_super_twisting", "backstepping_super_twisting"
    ]: ...
    @property
    def dof(self) -> int: ...
    @property
    def gains(self) -> dict[str, NDArray[np.float64] | float]: ...
    def step(
        self,
        t: float,
        y: ArrayLike,
        reference: ArrayLike,
        *,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """One sample of the device loop (arguments: see the class). Returns a new array of
        shape (dof,), or fills ``out`` (a writeable float64 array of that shape the caller
        owns) and returns it. ``y`` and ``reference`` given as C-contiguous float64 arrays
        are read in place (the fast path); other array-likes are converted first."""
    def reset(self) -> None: ...

@final
class ChainRun(_Run):
    """One tracking run of a :class:`SeaChain`: the log (``x`` rows ``[q, qd, q_m, qd_m]``,
    ``u`` the applied motor torque, N m), the reference ``q_ref, qd_ref`` at the logged times
    ``t``, the torque limit applied per joint (``u_limit``), how the run ended and its control
    samples."""

    @property
    def q_ref(self) -> NDArray[np.float64]: ...
    @property
    def qd_ref(self) -> NDArray[np.float64]: ...
    @property
    def u_limit(self) -> list[float]: ...

def simulate_chain(
    plant: SeaChain,
    controller: ChainLaw,
    *,
    reference: PiecewiseReference | GaitReference | Mapping[str, Any],
    duration: float,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    u_limit: ArrayLike | None = None,
    log_every: int | None = None,
) -> ChainRun:
    """The tracking run behind :func:`exoctl.chain.simulate_chain` (its docs)."""

@final
class SerialArmParams:
    """:attr:`SerialArm.params`: the links, gravity and the task point."""

    @property
    def links(self) -> list[ArmLink]: ...
    @property
    def gravity(self) -> NDArray[np.float64]:
        """(3,) gravity in the base frame, m/s^2."""
    @property
    def tool(self) -> NDArray[np.float64]:
        """(3,) the task point in the last link's frame, m."""
    def __getitem__(self, key: str, /) -> list[ArmLink] | NDArray[np.float64]: ...

@final
class SerialArm:
    """A rigid arm of 1 to 7 revolute joints, eq. (1) and (4) of paper 002. ``SerialArm()`` is
    paper 002's 4-joint arm: joints 1-4 of a Franka Emika Panda with the identified parameters
    of Gaz et al. (2019), links 5-7 lumped at the wrist centre. ``mass_scale`` multiplies every
    mass and inertia (a nominal model ``M0, C0, G0`` of eq. (2) is ``SerialArm(mass_scale=0.8)``
    when the true arm is ``SerialArm()``). Any other arm comes from :meth:`from_dh` (a DH
    table, either convention) or :meth:`from_urdf` (the chain between two links of a URDF).
    State ``[q (dof), qd (dof)]``; input: joint torque (add a human torque ``tau_h = J^T F_h``
    to it). ``jacobian`` is the (6, dof) geometric Jacobian of the task point (rows linear
    then angular velocity, base frame); ``forward_kinematics`` returns ``(position (3,),
    rotation (3, 3))`` of the task frame; ``derivative`` takes an optional human joint torque
    ``tau_h`` (eq. (2), (6)). Paper 002's laws (:class:`ArmPdGravity`,
    :class:`PrescribedPerformance`) and :func:`exoctl.arm.simulate_arm` take an arm of any size;
    their paper presets (``ArmPdGravity.paper``, ``exoctl.controllers.m1/m2/m3``) a 4-joint
    one (another count is a ``ValueError`` naming the argument)."""

    def __new__(cls, mass_scale: float = 1.0) -> SerialArm: ...
    @staticmethod
    def panda4() -> SerialArm: ...
    @staticmethod
    def from_dh(
        links: Sequence[Mapping[str, ArrayLike]],
        *,
        convention: Literal["modified", "standard"] = "modified",
        gravity: ArrayLike | None = None,
        tool: ArrayLike | None = None,
    ) -> SerialArm:
        """An arm from a DH table: one mapping per link (1 to 7) with ``a``, ``alpha``, ``d``
        (m, rad), ``offset`` (rad, default 0), ``mass`` (kg), ``com`` (3,) and ``inertia``
        (about the centre of mass, (3, 3) or ``(Ixx, Ixy, Ixz, Iyy, Iyz, Izz)``), both in that
        link's DH frame. ``convention``: ``"modified"`` (Craig: ``Rot_x(alpha) Trans_x(a)
        Rot_z(q + offset) Trans_z(d)``) or ``"standard"`` (``Rot_z(q + offset) Trans_z(d)
        Trans_x(a) Rot_x(alpha)``). ``gravity`` in the base frame (default ``(0, 0,
        -9.81)``); ``tool`` the task point in the last DH frame (default the origin)."""
    @staticmethod
    def from_urdf(path: str | os.PathLike[str], *, base: str, tip: str) -> SerialArm:
        """The chain from link ``base`` down to link ``tip`` of a URDF file: revolute and
        continuous joints are the arm's joints, fixed joints are folded into the body they
        attach to, links hanging off a chain body are folded into it with their joints at
        zero; prismatic, floating, planar and spherical joints on the chain are refused
        (``ValueError`` naming the joint), as are loops, missing links, negative or
        non-positive-semi-definite inertias, a singular ``M(q)`` and more than 7 joints.
        Gravity ``(0, 0, -9.81)`` in the base frame; the task point is ``tip``'s origin.
        ``joint_names`` and ``joint_limits`` give the URDF's."""
    @property
    def joint_names(self) -> list[str] | None:
        """The URDF's joint names, base first (``None`` for an arm not read from a URDF)."""
    @property
    def joint_limits(self) -> dict[str, NDArray[np.float64]] | None:
        """The URDF's limits: ``position`` (dof, 2) rad, ``velocity`` (dof,) rad/s and
        ``effort`` (dof,) N m, as written (infinite where none is given; a continuous joint
        has no position limit). ``None`` for an arm not read from a URDF."""
    def scaled(self, scale: float) -> SerialArm: ...
    @property
    def dof(self) -> int: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def params(self) -> SerialArmParams: ...
    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]: ...
    def gravity(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike
    ) -> NDArray[np.float64]: ...
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike
    ) -> NDArray[np.float64]: ...
    def forward_kinematics(
        self, q: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def derivative(
        self, x: ArrayLike, tau: ArrayLike, t: float = 0.0, tau_h: ArrayLike | None = None
    ) -> NDArray[np.float64]: ...
    def human_torque(self, q: ArrayLike, force: ArrayLike) -> NDArray[np.float64]: ...
    def energy(self, q: ArrayLike, qd: ArrayLike) -> float: ...
    def state(self, q: ArrayLike, qd: ArrayLike | None = None) -> NDArray[np.float64]: ...

@final
class ArmPdGravity:
    """M1 of paper 002: PD with gravity compensation, ``tau = -k_p e - k_d e' + G0(q)``,
    ``e = q - q_c``, on an arm of 1 to 7 joints. ``model`` is the nominal arm supplying ``G0``
    and the joint count ``dof`` (default: ``SerialArm()``, 4 joints). Gains: a scalar (every
    joint) or ``dof`` values (default: section IV.A's 135 and 62 on every joint, 85 N m).
    ``step(t, y, reference)``: ``y = [q, qd]`` (2 dof,), ``reference`` a ``(k, dof)``
    array-like of rows ``q, qd, qdd, ...`` (1 to 5 rows); it allocates nothing in the core.
    ``paper(model)``: section IV.A's M1 on a 4-joint ``model``."""

    def __new__(
        cls,
        *,
        kp: ArrayLike | None = None,
        kd: ArrayLike | None = None,
        model: SerialArm | None = None,
        tau_max: float | None = None,
    ) -> ArmPdGravity: ...
    @staticmethod
    def paper(model: SerialArm | None = None) -> ArmPdGravity: ...
    @property
    def gains(self) -> dict[str, NDArray[np.float64]]: ...
    @property
    def tau_max(self) -> NDArray[np.float64]: ...
    @property
    def dof(self) -> int: ...
    def step(
        self,
        t: float,
        y: ArrayLike,
        reference: ArrayLike,
        *,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """One sample of the device loop (arguments: see the class). Returns a new array of
        shape (dof,), or fills ``out`` (a writeable float64 array of that shape the caller
        owns) and returns it. ``y`` and ``reference`` given as C-contiguous float64 arrays
        are read in place (the fast path); other array-likes are converted first."""
    def reset(self) -> None: ...

@final
class PrescribedPerformance:
    """M2 / M3 of paper 002 (prescribed performance with neural backstepping, eq. (11)-(37)).

    On an arm of 1 to 7 joints: ``model`` is the nominal arm ``M0, C0, G0`` and gives the
    joint count ``dof`` (default ``SerialArm()``, 4 joints). ``form="predefined"`` is M3
    (eq. (12)-(15): ``t_conv``, ``phi``, ``rho_inf``); ``form="shifted"`` is M2 (eq. (11) on
    the shifted error ``e - psi(t) e(0)``: ``rho0``, ``rho_inf``, ``phi``, ``t_shift``).
    Gains (a scalar for every joint, or ``dof`` values): ``k1, k2, r1, r2, h1, h2, gamma``;
    ``p`` the leakage of (37); ``delta`` the regularisation of (36)'s Moore-Penrose term;
    ``lambda_max`` the clamp of ``|lambda|`` (reaching it is reported in ``status``). Network:
    ``nodes`` in (3, 7, 15) centres on the diagonal of ``[lo, hi]^(4 dof)`` (``centre_range``;
    the inputs ``[q, qd, alpha_bar, alpha_bar']``) with width ``width``;
    ``use_network=False`` drops it. On the 4-joint arm every omitted gain is section IV.A's
    per joint; on any other, each joint takes the paper's values of its joints 1 and 4
    (``k1 = 10``, ``k2 = 30``, ``r1 = r2 = 12``, ``h1 = h2 = 0.01``, ``gamma = 1``).
    ``on_bound``: what to do once an error reaches its bound (always reported in
    ``status``): ``"continue"`` with the clamped law (the paper's), or ``"fallback"`` to PD +
    G0 with ``fallback_kp``, ``fallback_kd`` (default M1's) for the rest of the run. Every
    omitted value is the paper's (section IV.A, one home: ``exo_core::papers::p002``).
    ``error_bounds(t, e0)``: the bounds ``(lower, upper)`` at times ``t`` since the start for
    the initial error ``e0`` of one joint: eq. (18) for M3, ``psi e0 -+ rho`` for M2."""

    def __new__(
        cls,
        form: str = "predefined",
        *,
        model: SerialArm | None = None,
        k1: ArrayLike | None = None,
        k2: ArrayLike | None = None,
        r1: ArrayLike | None = None,
        r2: ArrayLike | None = None,
        h1: ArrayLike | None = None,
        h2: ArrayLike | None = None,
        gamma: ArrayLike | None = None,
        p: float | None = None,
        delta: float | None = None,
        lambda_max: float | None = None,
        t_conv: float | None = None,
        phi: float | None = None,
        rho_inf: float | None = None,
        rho0: float | None = None,
        t_shift: float | None = None,
        nodes: int | None = None,
        centre_range: tuple[float, float] | None = None,
        width: float | None = None,
        use_network: bool | None = None,
        tau_max: float | None = None,
        on_bound: str = "continue",
        fallback_kp: ArrayLike | None = None,
        fallback_kd: ArrayLike | None = None,
    ) -> PrescribedPerformance: ...
    @property
    def nodes(self) -> int: ...
    @property
    def form(self) -> str: ...
    @property
    def use_network(self) -> bool: ...
    @property
    def on_bound(self) -> str: ...
    @property
    def gains(self) -> dict[str, NDArray[np.float64] | float]: ...
    @property
    def status(self) -> PpcStatus: ...
    @property
    def initial_error(self) -> NDArray[np.float64]: ...
    @property
    def dof(self) -> int: ...
    def error_bounds(
        self, t: ArrayLike, e0: float = 0.0
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def step(
        self,
        t: float,
        y: ArrayLike,
        reference: ArrayLike,
        *,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """One sample of the device loop (arguments: see the class). Returns a new array of
        shape (dof,), or fills ``out`` (a writeable float64 array of that shape the caller
        owns) and returns it. ``y`` and ``reference`` given as C-contiguous float64 arrays
        are read in place (the fast path); other array-likes are converted first."""
    def reset(self) -> None: ...

@final
class PpcStatus:
    """The bound events of one run of M2/M3: ``bound_samples`` (samples at which an error
    reached its bound), ``first_bound_time`` (s) and ``first_bound_joint`` of the first such
    sample, ``fallback_time`` (when the fallback took over, s), ``nonfinite_samples``
    (samples with a non-finite internal rate), ``samples`` (samples computed); ``None`` times
    when the event did not occur."""

    @property
    def bound_samples(self) -> int: ...
    @property
    def first_bound_time(self) -> float | None: ...
    @property
    def first_bound_joint(self) -> int | None: ...
    @property
    def fallback_time(self) -> float | None: ...
    @property
    def nonfinite_samples(self) -> int: ...
    @property
    def samples(self) -> int: ...
    def __getitem__(self, key: str, /) -> int | float | None: ...

@final
class ArmRun(_Run):
    """One tracking run: the log (``x`` rows ``[q, qd]``, ``u`` the applied torque, N m), the
    desired trajectory ``q_ref, qd_ref`` at the logged times ``t``, how the run ended, the
    control samples (all, and those with a torque at its limit) and, for M2/M3, the bound
    events and ``e(0)`` (``None`` for M1)."""

    @property
    def q_ref(self) -> NDArray[np.float64]: ...
    @property
    def qd_ref(self) -> NDArray[np.float64]: ...
    @property
    def ppc_status(self) -> PpcStatus | None: ...
    @property
    def initial_error(self) -> NDArray[np.float64] | None: ...

ARM_Q0: list[float]

class _Trajectory(TypedDict, total=False):
    """Eq. (44)'s trajectory, by key (omitted: section IV.A's): ``period`` (s), ``offset``,
    ``cos``, ``sin`` (a scalar or 4 values, rad). On an arm of other than 4 joints, a Fourier
    series of its ``dof`` joints ``offset + sum_k cos[k-1] cos(k w t) + sin[k-1] sin(k w t)``,
    ``w = 2 pi / period``: ``period`` (default ``2 pi``), ``offset`` (a scalar or dof values,
    default 0), ``cos`` and ``sin`` (one harmonic as a scalar or dof values, or
    ``(harmonics, dof)``, 1 to 64 rows; one of them alone: the other zero; default none)."""

    period: float
    offset: ArrayLike
    cos: ArrayLike
    sin: ArrayLike

class _TrackingSettings(TypedDict, total=False):
    """The tracking loop's settings (exo-py's ``TRACKING`` table on
    ``exo_core::papers::p002::TrackingSpec::default``: omitted or ``None``, section IV.A's):
    ``duration`` and ``dt`` the run length and RK4 step (s), ``q0``, ``qd0`` the initial
    joint state (dof values; on an arm of other than 4 joints ``q0`` defaults to the
    reference at ``t = 0``), ``u_limit`` the torque limit (N m), ``reference`` the trajectory
    (:class:`_Trajectory`, a :class:`PiecewiseReference` of the arm's joints, or a
    :class:`GaitReference` on a 2-joint arm; required on an arm of other than 4 joints)."""

    duration: float | None
    dt: float | None
    q0: ArrayLike | None
    qd0: ArrayLike | None
    u_limit: float | None
    reference: _Trajectory | GaitReference | PiecewiseReference | None

def simulate_arm(
    plant: SerialArm,
    controller: ArmPdGravity | PrescribedPerformance,
    *,
    log_every: int | None = None,
    **settings: Unpack[_TrackingSettings],
) -> ArmRun:
    """Runs the arm tracking loop: the arm ``plant`` under ``controller`` of as many joints
    (copied: the object passed keeps its state; another count is a ``ValueError`` naming
    ``plant``), explicit RK4 at ``dt``, controller sampled every step, torques clipped to
    ``u_limit`` (the keywords of :class:`_TrackingSettings`). On a 4-joint arm paper 002's
    loop (section IV.A) on eq. (44)'s trajectory (or ``reference``); on any other the same
    loop (``exo_core::sim::run_joint_tracking``, with the arm's joint limits) on the
    ``reference`` it requires (a Fourier dict, a :class:`PiecewiseReference` of the arm's
    joints, or a :class:`GaitReference` on 2 joints)."""

@final
class GaitReference:
    """A periodic hip/knee reference: a Fourier series with analytic derivatives up to the
    fourth.

    ``GaitReference()`` is paper 001's preset: Winter's normative gait fitted with 6
    harmonics, a 6.2 s cycle, mapped into the model's angle convention (``"horizontal"``: hip
    angle from the horizontal, knee flexion negative; ``"clinical"``: flexion angles
    unchanged). ``GaitReference.fourier(period, offset, cos, sin)`` builds any series
    ``q(t) = offset + sum_k cos[k-1] cos(k w t) + sin[k-1] sin(k w t)`` with
    ``w = 2 pi / period`` (``offset`` (2,), ``cos`` and ``sin`` (H, 2)). ``sample(t)``: a dict
    with keys q, qd, qdd, qddd, qdddd, each (n, 2) (or (2,) for a scalar ``t``)."""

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
class PiecewiseReference:
    """A piecewise-polynomial joint reference of 1 to 7 joints (a spline through waypoints or
    a recorded trajectory; build one with :mod:`exoctl.references`), with analytic
    derivatives up to the fourth (zero beyond the degree).

    ``breakpoints`` (m + 1,) strictly increasing, finite; ``coefficients`` (m, degree + 1,
    joints), powers ascending in the local variable ``t - breakpoints[i]`` on interval ``i``
    (scipy's ``PPoly.c`` with its first axis reversed and moved after the interval axis);
    degree at most 7. ``extrapolate``: ``"hold"`` (the end values, derivatives zero, before
    and after the range) or ``"periodic"`` (the range repeated). ``sample(t)``: a dict with
    keys q, qd, qdd, qddd, qdddd, each (n, joints) (or (joints,) for a scalar ``t``).
    :func:`simulate` takes a 2-joint one, :func:`simulate_arm` a 4-joint one."""

    def __new__(
        cls,
        breakpoints: ArrayLike,
        coefficients: ArrayLike,
        extrapolate: Literal["hold", "periodic"] = "hold",
    ) -> PiecewiseReference: ...
    @property
    def joints(self) -> int: ...
    @property
    def degree(self) -> int: ...
    @property
    def t_range(self) -> tuple[float, float]: ...
    @property
    def period(self) -> float:
        """The length of the range, s (the period when periodic)."""
    @property
    def extrapolate(self) -> str: ...
    @property
    def breakpoints(self) -> NDArray[np.float64]: ...
    @property
    def coefficients(self) -> NDArray[np.float64]: ...
    def sample(self, t: ArrayLike) -> dict[str, NDArray[np.float64]]: ...

class _Law:
    """What the five laws of paper 001 share: the preset, the gains, the limit, one sampled
    control step at a time."""

    @property
    def gains(self) -> dict[str, NDArray[np.float64]]:
        """The gains, as a dict of (2,) arrays keyed by the constructor's argument names."""
    @property
    def tau_max(self) -> NDArray[np.float64]:
        """Output limit per joint, N m, shape (2,)."""
    @property
    def state(self) -> NDArray[np.float64]:
        """Internal states of the sampled controller (integrators), shape (NC,)."""
    def step(
        self,
        t: float,
        y: ArrayLike,
        reference: ArrayLike,
        *,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """One control step: ``y`` the measured state (8,), ``reference`` rows q, qd[, qdd,
        qddd, qdddd] of shape (k, 2) (missing rows are zero). Internal states advance by
        forward Euler over the time since the previous call. Returns the saturated torque
        command (2,): a new array, or ``out`` (a writeable float64 array of shape (2,) the
        caller owns) filled with it. Inputs given as C-contiguous float64 arrays are read in
        place, the device loop's fast path; anything else array-like is converted first."""
    def reset(self) -> None:
        """Restores the initial internal state."""
    @property
    def step_status(self) -> str:
        """``"ok"``, or ``"held"`` when the latest ``step`` met a non-finite value inside the
        law (its command, or its states after a time jump): the states were not advanced and
        the last finite command (zero before the first) was returned."""
    @property
    def held_steps(self) -> int:
        """Steps since the last reset that held the last finite command."""

class _Cascade(_Law):
    """What the three cascaded laws share: the realisation of ``q_m^des'``, ``q_m^des''``."""

    @property
    def motor_reference(self) -> MotorReference:
        """How ``q_m^des'`` and ``q_m^des''`` are realised: ``kind`` (``"analytic"``,
        ``"filter"``, ``"levant"``) and its ``order`` and ``bandwidth`` (rad/s) or
        ``lipschitz`` (``None`` where the kind has none)."""
    @property
    def realisation(self) -> str:
        """The realisation as a short label (recorded in a result's ``setting``), with the
        discretisation when it is implicit."""
    @property
    def discretisation(self) -> str:
        """``"explicit"`` or ``"implicit"`` (backward-Euler super-twisting terms)."""

@final
class PdGravity(_Law):
    """PD with gravity compensation, paper 001 eq. (5): ``tau = Kp e + Kd e' + g(q_e)``,
    ``e = q_e^des - q_e``. ``motor_damping`` (default 0, the paper's law) adds
    ``-D_m (q_m' - q_e^des')``, damping on the motor side of the spring; it is not in the paper.
    Gains are a scalar (both joints) or a pair ``(hip, knee)``."""
    def __new__(
        cls,
        kp: ArrayLike,
        kd: ArrayLike,
        *,
        motor_damping: ArrayLike | None = None,
        model: SeaLeg | None = None,
        tau_max: float = 50.0,
    ) -> PdGravity: ...
    @staticmethod
    def paper() -> PdGravity:
        """The paper's preset (Table 4 gains, Table 2 model, 50 N m limit)."""
    @property
    def kp(self) -> NDArray[np.float64]: ...
    @property
    def kd(self) -> NDArray[np.float64]: ...
    @property
    def motor_damping(self) -> NDArray[np.float64]: ...
    @property
    def model(self) -> SeaLeg: ...

@final
class Pid(_Law):
    """PID, paper 001 eq. (11)-(12): ``tau = Kp e + Kd e' + Ki xi``, ``xi' = e``,
    ``e = q_e^des - q_e``, no gravity compensation. Anti-windup by conditional integration
    (the integral of a joint is frozen while its command saturates in the error's direction)."""
    def __new__(
        cls, kp: ArrayLike, ki: ArrayLike, kd: ArrayLike, *, tau_max: float = 50.0
    ) -> Pid: ...
    @staticmethod
    def paper() -> Pid:
        """The paper's preset (Table 4 gains, 50 N m limit)."""

@final
class MotorReference:
    """How a cascaded law realises ``q_m^des'`` and ``q_m^des''``."""

    @property
    def kind(self) -> str:
        """``"analytic"``, ``"filter"`` (command filter) or ``"levant"`` (differentiator)."""
    @property
    def order(self) -> int | None:
        """The filter's or differentiator's order (``None`` for ``"analytic"``)."""
    @property
    def bandwidth(self) -> float | None:
        """The filter's bandwidth, rad/s (``None`` unless ``"filter"``)."""
    @property
    def lipschitz(self) -> float | None:
        """The differentiator's Lipschitz constant (``None`` unless ``"levant"``)."""

class _CascadeSettings(TypedDict, total=False):
    """The keywords the three cascaded laws share (the core's ``LawSettings``, one table in
    ``exo-py``'s ``controllers.rs``), each optional: ``tau_max`` the output limit per joint (N m,
    default 50); ``model`` the law's model of the leg (default Table 2's); how ``q_m^des'``,
    ``q_m^des''`` are realised (:class:`MotorReference`; ``None`` keeps the law's default):
    ``motor_reference`` (``"analytic"``, ``"filter"`` or ``"levant"``), ``reference_order``
    (the filter's or differentiator's order), ``bandwidth`` (the filter's, rad/s) and
    ``lipschitz`` (the differentiator's constant)."""

    tau_max: float
    model: SeaLeg | None
    motor_reference: str | None
    reference_order: int | None
    bandwidth: float | None
    lipschitz: float | None

class _SuperTwistingSettings(_CascadeSettings, total=False):
    """:class:`_CascadeSettings` and the discretisation of the super-twisting terms:
    ``discretisation`` (``"explicit"``, default, or ``"implicit"``: backward Euler) and
    ``period`` (the sample period the implicit terms are solved for, s; only with
    ``"implicit"``)."""

    discretisation: str
    period: float | None

LAWS: list[tuple[str, type[PdGravity | Pid | CtSmc | CtSuperTwisting | BacksteppingSuperTwisting]]]
"""Paper 001's law registry (``papers::p001::LawKind``): table name and class, in table order."""
CASCADE_LAWS: list[type[CtSmc | CtSuperTwisting | BacksteppingSuperTwisting]]
"""The registry's cascaded laws (an outer link stage and an inner motor loop)."""

@final
class CtSmc(_Cascade):
    """Computed-torque sliding mode control, paper 001 eq. (17)-(26): link law
    ``u_d = M (q_des'' - Lambda e' - k sat(s/phi)) + C q' + g``, ``s = e' + Lambda e``,
    ``e = q_e - q_des``; motor reference ``q_m^des = K^-1 u_d + q_e``; motor loop
    ``tau = J q_m^des'' - Kv e_m' - Kp e_m + B q_m' + K (q_m - q_e)``. ``phi``: boundary
    layer (not given in the paper; default 0.01 rad/s), one for both joints."""
    def __new__(
        cls,
        *,
        k: ArrayLike | None = None,
        lambda_: ArrayLike | None = None,
        kp_motor: ArrayLike | None = None,
        kv_motor: ArrayLike | None = None,
        phi: ArrayLike | None = None,
        **shared: Unpack[_CascadeSettings],
    ) -> CtSmc: ...
    @staticmethod
    def paper() -> CtSmc:
        """The paper's preset (Table 4 gains, Table 2 model, 50 N m limit)."""

@final
class CtSuperTwisting(_Cascade):
    """Computed-torque super-twisting sliding mode control, paper 001 eq. (27)-(33):
    ``u = M (q_des'' - Lambda e' + v) + C q' + g`` with ``v = -k1 |s|^(1/2) sign(s) + z``,
    ``z' = -k2 sign(s)``; the motor reference and loop as CtSmc. ``sqrt_floor`` regularises the
    derivatives of ``|s|^(1/2)`` fed forward to the motor loop (default 1e-6 rad/s)."""
    def __new__(
        cls,
        *,
        k1: ArrayLike | None = None,
        k2: ArrayLike | None = None,
        lambda_: ArrayLike | None = None,
        kp_motor: ArrayLike | None = None,
        kv_motor: ArrayLike | None = None,
        sqrt_floor: float = 1e-6,
        feedforward: str = "full",
        **shared: Unpack[_SuperTwistingSettings],
    ) -> CtSuperTwisting: ...
    @staticmethod
    def paper() -> CtSuperTwisting:
        """The paper's preset (Table 4 gains, Table 2 model, 50 N m limit)."""

@final
class BacksteppingSuperTwisting(_Cascade):
    """Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49):
    ``q_m^des = q_e + K^-1 [M V' + C V + g - Kd r]``, ``V = q_des' - Lambda e``,
    ``r = q_e' - V``; motor surface ``s = e_m' + e_m`` and
    ``tau = B q_m' + K (q_m - q_e) + J q_m^des'' - J e_m' - J (K1 |s|^(1/2) sign(s) +
    K2 integral |s|^(1/2) sign(s))``. ``k1``, ``k2`` are controller gains, not springs."""
    def __new__(
        cls,
        *,
        kd: ArrayLike | None = None,
        lambda_: ArrayLike | None = None,
        k1: ArrayLike | None = None,
        k2: ArrayLike | None = None,
        **shared: Unpack[_SuperTwistingSettings],
    ) -> BacksteppingSuperTwisting: ...
    @staticmethod
    def paper() -> BacksteppingSuperTwisting:
        """The paper's preset (Table 4 gains, Table 2 model, 50 N m limit)."""

@final
class Swarm:
    """Particle swarm of paper 001 (section 3.1) as an ask/tell state machine: ``ask()`` gives
    the positions (particles, dims), ``tell(costs)`` takes their costs. Seeded; the run depends
    only on the seed and the costs, so particles may be evaluated anywhere, in any order. The
    settings' defaults are the core's (``PsoConfig::paper``, :func:`swarm_defaults`)."""
    def __new__(
        cls,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        particles: int = ...,
        iterations: int = ...,
        cycles: int = ...,
        shrink: float = ...,
        w_start: float = ...,
        w_end: float = ...,
        c1: float = ...,
        c2: float = ...,
        max_velocity: float = ...,
        seed: int = ...,
    ) -> Swarm: ...
    def ask(self) -> NDArray[np.float64]:
        """Positions to evaluate, shape (particles, dims)."""
    def tell(self, costs: ArrayLike) -> None:
        """Takes the costs of the last ``ask()`` (NaN counts as +inf)."""
    @property
    def finished(self) -> bool: ...
    @property
    def best(self) -> NDArray[np.float64]: ...
    @property
    def best_cost(self) -> float: ...
    @property
    def finite_evaluations(self) -> int:
        """Evaluations told so far that returned a finite cost (0: nothing was evaluated
        successfully, and ``best`` is only the first particle's starting point)."""
    @property
    def history(self) -> NDArray[np.float64]: ...

@final
class GainProblem:
    """One gain-tuning problem of paper 001: eq. (52) on one settling plus one scored gait
    cycle (``settle``, ``window``: default one period each), for the registry law named
    ``controller``; the settings' defaults and rules are the core's ``GainProblem::new``."""
    def __new__(
        cls,
        controller: str,
        plant: SeaLeg,
        model: SeaLeg,
        reference: GaitReference,
        *,
        dt: float = 1e-3,
        control_period: float = 1e-3,
        continuous: bool = False,
        weights: ArrayLike = (1.0, 1.0, 1.0, 1e4),
        normalization: ArrayLike = ((1e-12, 1.0), (1e-10, 1e2), (1e0, 1e12)),
        log_every: int = 1,
        tau_limit: float = 50.0,
        settle: float | None = None,
        window: float | None = None,
        jacobian_every: int = 1,
    ) -> GainProblem: ...
    @property
    def gain_names(self) -> list[str]:
        """Gain names in the order of a particle's coordinates (each a hip, knee pair)."""
    def evaluate(self, positions: ArrayLike, threads: int | None = None) -> NDArray[np.float64]:
        """Costs of the rows of ``positions`` (n, dims), evaluated in parallel in Rust with the
        GIL released; the result does not depend on ``threads``."""

class _Sensor(TypedDict, total=False):
    """Seeded encoders (``sensor=`` of :func:`simulate`; exo-py's ``SENSOR`` table on the
    core's ``EncoderSettings``): ``counts_per_rev`` (required), ``angle_noise_std`` (rad,
    default 0), ``seed`` (default 42)."""

    counts_per_rev: Required[float]
    angle_noise_std: float
    seed: int

class _RunSettings(TypedDict, total=False):
    """:func:`simulate`'s keywords after ``dt`` (exo-py's ``RUN`` table on the core's
    ``papers::p001::RunSpec``: its defaults and run-mode rules; omitted, or ``None`` where
    the type allows it, a default): ``control_period`` (s, default ``dt``), ``x0`` (8,),
    ``u_limit`` (a scalar or a pair, N m), ``log_every`` (1), ``t0`` (s, 0), ``integrator``
    (``"rk4"`` or ``"ros2"``), ``continuous`` (False), ``jacobian_every`` (1), ``sensor``
    (:class:`_Sensor`; default perfect measurement), ``inner_loop`` (``"sampled"``, default,
    or ``"continuous"``) and ``checks`` (any of ``saturation_share``, ``tracking_bound``,
    ``max_angle``, ``max_velocity``)."""

    control_period: float | None
    x0: ArrayLike | None
    u_limit: ArrayLike | None
    log_every: int
    t0: float
    integrator: str | None
    continuous: bool
    jacobian_every: int
    sensor: _Sensor | None
    inner_loop: str
    checks: dict[str, float] | None

class _BatchRun(_RunSettings, total=False):
    """An entry of :func:`simulate_batch`'s ``runs``: :func:`simulate`'s arguments, ``dt``
    optional (default 1e-3)."""

    plant: Required[SeaLeg]
    controller: Required[Any]
    reference: Required[GaitReference | PiecewiseReference]
    duration: Required[float]
    dt: float

def simulate(
    plant: SeaLeg,
    controller: Any,
    reference: GaitReference | PiecewiseReference,
    duration: float,
    dt: float,
    **settings: Unpack[_RunSettings],
) -> SeaLegRun:
    """Runs one closed-loop simulation with the keywords of :class:`_RunSettings`; returns a
    :class:`SeaLegRun`."""

def simulate_batch(runs: list[_BatchRun], threads: int | None = None) -> list[SeaLegRun]:
    """Runs many independent simulations in parallel (rayon), each described by a dict of
    `simulate`'s arguments (``dt`` default 1e-3). Results come back in the order of ``runs``,
    each identical to the same run made alone, whatever ``threads`` is."""

# --- batches of runs of any plant (crates/exo-py/src/batch.rs) ----------------------------

def request_interrupt() -> None:
    """Asks every run in progress to stop at its next check, as Ctrl-C does: each raises
    ``KeyboardInterrupt`` within a few milliseconds. Cleared when the last run in flight ends.
    ``exoctl.simulate_batch`` calls it on Ctrl-C for the arm and chain runs of its thread
    pool (a worker thread sees no signal)."""

def closed_loop_jacobian(
    plant: SeaLeg,
    controller: Any,
    reference: GaitReference,
    *,
    t: float = 0.0,
    x: ArrayLike | None = None,
    xc: ArrayLike | None = None,
    u_limit: ArrayLike | None = None,
    control_period: float | None = None,
    dt: float = 1e-5,
) -> NDArray[np.float64]:
    """Jacobian of the continuous-time closed loop (plant states, then the law's internal
    states) at time ``t`` about state ``x`` (default: the gravity-consistent state on the
    reference) and internal states ``xc`` (default: their initial values), shape (8 + NC,
    8 + NC); a cascade's restricted to the internal states that carry dynamics. With
    ``control_period``: the Jacobian of the sampled loop's one-period map instead (plant
    integrated with RK4 steps of ``dt``)."""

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

class _HybridParams(TypedDict):
    masses: list[float]
    inertias: list[float]
    lengths: list[float]
    coms: list[float]
    gravity: float
    motor_limit: list[float]
    passive_damping: list[float]
    t_activation: list[float]
    t_fatigue: list[float]
    t_recovery: list[float]
    mu_min: list[float]
    peak_torque: list[float]
    optimal_angle: list[float]
    angle_width: list[float]
    max_speed: list[float]
    direction: list[float]
    disturbance_amplitude: list[float]
    disturbance_frequency: list[float]

@final
class HybridSitToStand:
    """Paper 000's hybrid exoskeleton in its 2-DOF sit-to-stand instance (eq. (1)-(4)).

    Joints ``[knee, hip]`` (rad; knee -pi/2 and hip pi/2 sitting, both 0 standing). State
    ``[theta (2), theta' (2), a (4), mu (4)]``, muscles in the order knee extensor, knee flexor,
    hip extensor, hip flexor. Input ``[u_F (4) in [0, 1], u_M (2) in N m]``. Keyword overrides
    (the names of :meth:`params`): masses, inertias, lengths, coms (pairs: thigh, trunk),
    gravity, motor_limit, passive_damping (scalar or pair), per muscle (scalar or four values)
    t_activation, t_fatigue, t_recovery, mu_min, peak_torque, optimal_angle, angle_width,
    max_speed, direction, and per joint disturbance_amplitude, disturbance_frequency.
    """

    def __new__(cls, **overrides: Any) -> HybridSitToStand: ...
    def replace(self, **overrides: Any) -> HybridSitToStand: ...
    def params(self) -> _HybridParams: ...
    @staticmethod
    def sitting() -> NDArray[np.float64]: ...
    @staticmethod
    def seat_off() -> NDArray[np.float64]: ...
    @staticmethod
    def standing() -> NDArray[np.float64]: ...
    def state(
        self,
        theta: ArrayLike,
        theta_dot: ArrayLike | None = None,
        activation: float = 0.0,
        fatigue: float = 1.0,
    ) -> NDArray[np.float64]: ...
    def derivative(self, x: ArrayLike, u: ArrayLike, t: float = 0.0) -> NDArray[np.float64]: ...
    def fes_torque(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def mass_matrix(self, theta: ArrayLike) -> NDArray[np.float64]: ...
    def gravity_torque(self, theta: ArrayLike) -> NDArray[np.float64]: ...
    def inverse_dynamics(
        self, theta: ArrayLike, theta_dot: ArrayLike, theta_ddot: ArrayLike
    ) -> NDArray[np.float64]:
        """Inverse dynamics ``J theta'' + C theta' + G - tau_p``: the actuation that produces
        the motion ``(theta, theta', theta'')`` (rows of shape ``(n, 2)`` or single vectors)."""
    def rest(
        self, activation: ArrayLike, fatigue: ArrayLike, duration: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Muscle states ``(activation, fatigue)`` (four each) after resting ``duration`` s
        without stimulation: the seated rest between trials."""

@final
class AllocationStatus(_Named):
    SOLVED: AllocationStatus
    ALMOST_SOLVED: AllocationStatus
    FALLBACK: AllocationStatus

@final
class AllocationStep:
    """One allocation. ``stimulation`` (2,) ``[extensor, flexor]`` in [0, 1] to apply now;
    ``fes_torque``, ``motor_torque`` predicted at the next step (N m); ``share`` the FES share
    ``iota`` at the next step (eq. (27)); ``cost`` the exact ``J`` of the returned plan;
    ``status`` how the solve ended; ``iterations`` QPs solved (Clarabel, interior) or gradient
    iterations; ``inner_iterations`` interior-point iterations summed over the QPs."""

    @property
    def stimulation(self) -> NDArray[np.float64]: ...
    @property
    def fes_torque(self) -> float: ...
    @property
    def motor_torque(self) -> float: ...
    @property
    def share(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def status(self) -> AllocationStatus: ...
    @property
    def iterations(self) -> int: ...
    @property
    def inner_iterations(self) -> int: ...

@final
class AllocationLog:
    """Every allocation of a trial, one entry per allocation (columns as numpy arrays): time
    ``t`` (s), ``joint`` (0 knee, 1 hip), the stimulation of the ``extensor`` and the
    ``flexor``, the predicted ``fes_torque`` and ``motor_torque`` at the next step (N m), the
    FES ``share``, the plan's ``cost``, ``iterations`` and ``inner_iterations``, the wall time
    of each solve ``micros`` (diagnostics) and each ``status``."""

    @property
    def t(self) -> NDArray[np.float64]: ...
    @property
    def joint(self) -> NDArray[np.int64]: ...
    @property
    def extensor(self) -> NDArray[np.float64]: ...
    @property
    def flexor(self) -> NDArray[np.float64]: ...
    @property
    def fes_torque(self) -> NDArray[np.float64]: ...
    @property
    def motor_torque(self) -> NDArray[np.float64]: ...
    @property
    def share(self) -> NDArray[np.float64]: ...
    @property
    def cost(self) -> NDArray[np.float64]: ...
    @property
    def iterations(self) -> NDArray[np.int64]: ...
    @property
    def inner_iterations(self) -> NDArray[np.int64]: ...
    @property
    def micros(self) -> NDArray[np.float64]: ...
    @property
    def status(self) -> list[AllocationStatus]: ...
    def __len__(self) -> int: ...

@final
class QpData:
    """The last QP in Clarabel's form ``min x'Px/2 + q'x, A x + s = b, s in {0}^equalities x
    R+``: dense ``P`` (full, symmetric), ``q``, dense ``A``, ``b``, the number of equality rows
    ``equalities`` (the first rows of ``A``) and the solution ``x``."""

    @property
    def P(self) -> NDArray[np.float64]: ...
    @property
    def q(self) -> NDArray[np.float64]: ...
    @property
    def A(self) -> NDArray[np.float64]: ...
    @property
    def b(self) -> NDArray[np.float64]: ...
    @property
    def equalities(self) -> int: ...
    @property
    def x(self) -> NDArray[np.float64]: ...

class _AllocationDefaults(TypedDict):
    horizon: int
    step: float
    solver: str
    formulation: str
    w: float
    u_offset: float
    stimulation_penalty: float
    rate_penalty: float
    slack: float
    slack_linear: float
    torque_scale: float | None
    stimulation_bounds: tuple[float, float]
    qp_tolerance: float
    qp_max_iterations: int
    max_iterations: int | None
    tolerance: float | None

def allocation_defaults() -> _AllocationDefaults: ...

class _SwarmDefaults(TypedDict):
    particles: int
    iterations: int
    cycles: int
    shrink: float
    w_start: float
    w_end: float
    c1: float
    c2: float
    max_velocity: float
    seed: int

def swarm_defaults() -> _SwarmDefaults: ...
def paper001_window_cost(
    q: ArrayLike,
    qd: ArrayLike,
    q_ref: ArrayLike,
    qd_ref: ArrayLike,
    u: ArrayLike,
    sample: float,
    *,
    weights: ArrayLike | None = None,
    normalization: ArrayLike | None = None,
    tau_limit: float | None = None,
) -> float:
    """Eq. (52) of one logged window: ``q, qd, q_ref, qd_ref, u`` of shape (rows, dof), 1 to 7
    joints, sampled every ``sample`` s; ``weights`` (W1..W4), ``normalization`` (3 rows of
    (lo, hi)) and ``tau_limit`` default to the paper's (use :func:`exoctl.tune.paper001_cost`
    on a run)."""

@disjoint_base
class MpcAllocator:
    """The MPC allocation of one joint's torque between FES and motor (paper 000, eq. (27),
    (49), Table 1); ``exoctl.allocation.MpcAllocator`` extends it with its settings."""

    def __new__(
        cls, plant: HybridSitToStand | None = None, joint: str = "knee", **settings: Any
    ) -> Self: ...
    @property
    def horizon(self) -> int: ...
    @property
    def step_length(self) -> float: ...
    def step(
        self,
        demand: ArrayLike,
        gains: ArrayLike,
        activation: ArrayLike,
        fatigue: ArrayLike,
        previous: ArrayLike | None = None,
    ) -> AllocationStep:
        """Allocate.

        demand : (H,) predicted joint torque demand (N m) at steps 1..H.
        gains : (2, H) torque gains (N m per unit ``mu a``) of the extensor and the flexor
            along the predicted motion (``peak_torque * torque-angle * torque-velocity``).
        activation, fatigue : (2,) current muscle states in [0, 1].
        previous : (2,) stimulation applied over the previous step (default 0).

        Returns an :class:`AllocationStep`: ``stimulation`` (2,) to apply now; ``fes_torque``,
        ``motor_torque`` predicted at the next step (N m); ``share`` the FES share ``iota``
        (eq. (27)); ``cost`` the exact ``J`` of the plan; ``status`` an
        :class:`AllocationStatus` (``FALLBACK``: the previous plan, shifted and clipped, was
        returned because the solve failed); ``iterations`` QPs or gradient iterations and
        ``inner_iterations`` interior-point iterations summed over the QPs.
        """
    def cost(
        self,
        u: ArrayLike,
        demand: ArrayLike,
        gains: ArrayLike,
        activation: ArrayLike,
        fatigue: ArrayLike,
        previous: ArrayLike | None = None,
    ) -> float:
        """The exact cost ``J`` of a plan ``u`` of shape (2, H)."""
    def plan(self) -> NDArray[np.float64]:
        """The current plan, shape (2, H)."""
    def counters(self) -> tuple[int, int]:
        """``(allocations, fallbacks)`` since construction or :meth:`reset`."""
    def reset(self) -> None:
        """Forget the plan and the counters."""
    def qp_data(self) -> QpData | None:
        """The last QP (dense ``P``, ``q``, ``A``, ``b``, ``equalities``, solution ``x``), in
        Clarabel's form ``min x'Px/2 + q'x, A x + s = b, s in {0}^equalities x R+`` (the same
        QP for ``solver="interior"``); ``None`` for the gradient method."""

@final
class SitToStandRun(_Run):
    """One sit-to-stand trial: ``t`` (n,) logged times (s), ``x`` (n, 12) states ``[theta,
    theta', a (4), mu (4)]``, ``u`` (n, 6) commands ``[u_F (4), u_M (2)]``, ``r`` (n, 6) the
    desired motion ``[theta_d, theta_d', theta_d'']``; how the run ended (``outcome``,
    ``status``); the control samples at a limit and all of them; per joint ``counters``
    ``(allocations, fallbacks)``; ``rejected`` allocations (invalid input); every allocation
    made (``allocations``, empty under the NN-ILC)."""

    @property
    def r(self) -> NDArray[np.float64]: ...
    @property
    def status(self) -> RunStatus: ...
    @property
    def counters(self) -> list[tuple[int, int]]: ...
    @property
    def rejected(self) -> int: ...
    @property
    def allocations(self) -> AllocationLog: ...

class _TrialDefaults(TypedDict):
    hip: list[float]
    timing: list[float]
    settle: float
    dt: float
    control_period: float
    allocation: _AllocationDefaults | None
    omega: float
    motor_only: bool
    allocate: list[bool]
    activation: list[float]
    fatigue: list[float]
    log_every: int

def sit_to_stand_defaults() -> _TrialDefaults: ...

class _TrialSettings(TypedDict, total=False):
    """A trial's motion, sampling and allocation (exo-py's ``TRIAL`` table on
    ``papers::p000::TrialSpec::new``; omitted or ``None``, :func:`sit_to_stand_defaults`):
    ``hip`` the hip constraint's 6 Bezier coefficients, ``timing`` ``[start, rise, stand,
    descend]`` (s), ``settle`` (s), ``dt`` the RK4 step (s; the control period too unless
    ``control_period`` is given), ``allocation`` the MPC allocation's settings (the keys of
    :func:`allocation_defaults`)."""

    hip: ArrayLike | None
    timing: ArrayLike | None
    settle: float | None
    dt: float | None
    control_period: float | None
    allocation: dict[str, str | ArrayLike | None] | None

class _TrialStart(TypedDict, total=False):
    """A trial's start (exo-py's ``START`` table): the muscle states ``activation`` and
    ``fatigue`` (a scalar or four values; default resting, fresh) and ``log_every``."""

    activation: ArrayLike | None
    fatigue: ArrayLike | None
    log_every: int | None

class _SitToStandSettings(_TrialSettings, _TrialStart, total=False):
    """:func:`simulate_sit_to_stand`'s keywords: :class:`_TrialSettings`,
    :class:`_TrialStart` and the baseline's own (exo-py's ``BASELINE`` table): ``omega`` the
    output loop's natural frequency (rad/s), ``motor_only`` (no FES), ``allocate`` the joints
    allocated ``(knee, hip)``."""

    omega: float | None
    motor_only: bool
    allocate: tuple[bool, bool] | None

def simulate_sit_to_stand(
    plant: HybridSitToStand | None = None,
    nominal: HybridSitToStand | None = None,
    **settings: Unpack[_SitToStandSettings],
) -> SitToStandRun: ...

class _NnIlcParams(TypedDict, total=False):
    """The NN-ILC's parameters by keyword (exo-py's ``NN_ILC`` table; ``NnIlc.params()``
    returns every one)."""

    lambda1: float
    lambda2: float
    alpha3: float
    switching: float
    boundary_layer: float
    beta2: float
    gamma: float
    b_q: float
    xi: float
    kappa1: float
    kappa2: float
    beta: float
    omega_width: float
    hidden: int
    omega_nodes: int
    seed: int
    learning: bool
    eb_sign: str
    fixed_share: tuple[float, float] | None

class _NnIlcSettings(_TrialSettings, _NnIlcParams, total=False):
    """:class:`NnIlc`'s keywords: the trial's settings and the parameters."""

@final
class NnIlc:
    def __new__(
        cls, nominal: HybridSitToStand | None = None, **settings: Unpack[_NnIlcSettings]
    ) -> NnIlc: ...
    def run_trial(
        self, plant: HybridSitToStand | None = None, **start: Unpack[_TrialStart]
    ) -> SitToStandRun: ...
    def reset_trial(self) -> None: ...
    def reset(self) -> None: ...
    @property
    def trials(self) -> int: ...
    @property
    def timing(self) -> tuple[list[float], float]: ...
    @property
    def hip(self) -> list[float]: ...
    def params(self) -> _NnIlcParams: ...

@final
class HriRun:
    """One interaction run: one row per logged sample of the hand (task plane: ``x, v, x_d,
    x_c, x_hat, force, damping``), the sEMG stiffness ``k_x``, the subject's ``k_h``, the
    envelope ``mu_bar`` and the joints (``tau, q, qd, q_c``). ``status``: ``COMPLETED``, or
    ``DIVERGED`` (the state became non-finite at ``diverged_at``); ``bound_samples``: samples
    at which the inner loop's error reached its bound."""

    @property
    def t(self) -> NDArray[np.float64]: ...
    @property
    def x(self) -> NDArray[np.float64]: ...
    @property
    def v(self) -> NDArray[np.float64]: ...
    @property
    def x_d(self) -> NDArray[np.float64]: ...
    @property
    def x_c(self) -> NDArray[np.float64]: ...
    @property
    def x_hat(self) -> NDArray[np.float64]: ...
    @property
    def force(self) -> NDArray[np.float64]: ...
    @property
    def k_x(self) -> NDArray[np.float64]: ...
    @property
    def k_h(self) -> NDArray[np.float64]: ...
    @property
    def mu_bar(self) -> NDArray[np.float64]: ...
    @property
    def damping(self) -> NDArray[np.float64]: ...
    @property
    def tau(self) -> NDArray[np.float64]: ...
    @property
    def q(self) -> NDArray[np.float64]: ...
    @property
    def qd(self) -> NDArray[np.float64]: ...
    @property
    def q_c(self) -> NDArray[np.float64]: ...
    @property
    def status(self) -> RunStatus: ...
    @property
    def diverged_at(self) -> float | None: ...
    @property
    def bound_samples(self) -> int: ...

HRI_START_POSE: list[float]

class _HriSettings(TypedDict, total=False):
    """One interaction run's settings (exo-py's ``HRI`` table on
    ``exo_core::papers::p002::HriConfig::study``: omitted or ``None``, the study's value):
    ``subject`` overrides of the simulated human (``centre`` (2,), ``amplitude`` (2,),
    ``period`` (s), ``k_h0`` (N/m), ``k_gain``, ``c_lo``, ``c_hi``, ``tremor_rms`` (N),
    ``seed``); ``params`` overrides of the controllers' parameters (:func:`hri_default_params`);
    ``duration`` (s, default one period of the figure eight); ``dt`` the RK4 step and control
    period (s); ``nominal_scale`` the masses of the inner loop's nominal model relative to the
    true arm."""

    subject: dict[str, ArrayLike] | None
    params: dict[str, float] | None
    duration: float | None
    dt: float | None
    nominal_scale: float | None

class _HriRunSettings(_HriSettings):
    """An entry of :func:`simulate_hri_batch`'s ``runs``: ``strategy`` (required) and
    :class:`_HriSettings`."""

    strategy: str

def simulate_hri(strategy: str, *, log_every: int = 1, **settings: Unpack[_HriSettings]) -> HriRun:
    """Runs paper 002's interaction loop (section IV.B) for controller ``strategy`` ('C1',
    'C2', 'C3') and one simulated subject, with the keywords of :class:`_HriSettings`."""

def simulate_hri_batch(runs: list[_HriRunSettings], *, log_every: int = 1) -> list[HriRun]:
    """Runs many interaction loops in parallel (rayon); ``runs`` is a list of dicts with the
    keyword arguments of :func:`simulate_hri` (``strategy`` required). Results in input
    order, identical to the serial runs whatever the thread count."""

def hri_default_params() -> list[tuple[str, float]]:
    """The study's controller parameters (``exo_core::papers::p002::HriParams::paper``), by
    the names :func:`simulate_hri`'s ``params`` takes."""

def process_emg(
    emg: ArrayLike, rate: float, window: int, cutoff: float | None = None
) -> NDArray[np.float64]:
    """The envelope ``mu_f`` of eq. (40)-(41) and the low-pass filter for a recorded ``(n, 8)``
    sEMG array sampled at ``rate`` Hz (moving average over ``window`` samples, Butterworth
    cut-off ``cutoff`` Hz, default the study's). Not normalised."""

def emg_stiffness(
    mu_bar: ArrayLike,
    *,
    varphi: float | None = None,
    k_min: float | None = None,
    k_max: float | None = None,
) -> NDArray[np.float64]:
    """Eq. (42)-(43): the admittance stiffness ``K_x`` for normalised envelopes ``mu_bar``
    (``varphi``, ``k_min``, ``k_max`` default to the study's)."""

def synthesize_emg(
    c: ArrayLike, *, seed: int = 0, rest: float | None = None, noise: float | None = None
) -> NDArray[np.float64]:
    """Synthetic 8-channel sEMG (rows of 8) for the co-contraction levels ``c`` (one per
    sample): amplitude-modulated Gaussian noise, channel gains and noise from ``seed``
    (``rest`` and ``noise`` default to the study's)."""

def hri_start_point() -> tuple[float, float]: ...
def time_hri_step(strategy: str, steps: int = 10_000) -> float: ...

@final
class AdmittanceLoop:
    """Paper 002's outer loop around a joint-space law on any arm of 1 to 7 joints: the sensed
    handle force drives the admittance (3), ``M_x x_c'' + B_x x_c' + K_x (x_c - x_d) = F_h``,
    in the arm's task plane (base-frame X and Y) about the rest point ``x_d`` (default: the
    task point of ``q0``); the CLIK (5), ``q_c' = K_c J^T (x_c - psi(q_c))`` with the height
    held, turns ``x_c`` into the joint command that ``inner`` tracks. Paper 002's C1 is this
    loop with ``K_x = 0`` around M3 (:class:`InteractionController` adds the sEMG stiffness and
    the intention estimate of C3). ``inner`` is an :class:`ArmPdGravity` or a
    :class:`PrescribedPerformance` of as many joints as ``arm`` (copied: the loop steps its own
    copy; M3 gets no human-torque feed-forward here). ``mass``, ``damping`` (N s/m) and
    ``stiffness`` (N/m, default 0) are scalars or one value per task axis; ``period`` is the
    control period (s, default 1e-3) by which the admittance and the CLIK advance. Allocation-
    free in the core."""

    def __new__(
        cls,
        arm: SerialArm,
        inner: ArmPdGravity | PrescribedPerformance,
        *,
        mass: ArrayLike,
        damping: ArrayLike,
        clik_gain: float,
        q0: ArrayLike,
        stiffness: ArrayLike | None = None,
        period: float | None = None,
        rest_point: ArrayLike | None = None,
    ) -> AdmittanceLoop: ...
    def step(
        self,
        t: float,
        y: ArrayLike,
        force: ArrayLike,
        *,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """One control sample: ``y = [q, qd]`` (2 dof,), the sensed force (2,), N; the joint
        torques (dof,), a new array or written into ``out`` (a writeable float64 array of
        that shape the caller owns, checked before the loop steps) and returned."""
    def reset(self) -> None: ...
    @property
    def dof(self) -> int: ...
    @property
    def x_c(self) -> NDArray[np.float64]:
        """The admittance's output (2,), m."""
    @property
    def q_c(self) -> NDArray[np.float64]:
        """The CLIK's joint command (dof,), rad."""
    @property
    def rest_point(self) -> NDArray[np.float64]:
        """The rest point ``x_d`` (2,), m."""

@final
class InteractionController:
    """The robot side of paper 002's interaction controller, for a device loop: one call per
    control sample with the measured joint state, handle force and 8-channel sEMG sample
    (eq. (40)-(43), (38), (3), (5) and M3's (36)).

    ``strategy``: 'C1', 'C2' or 'C3'; ``params``: overrides of ``exoctl.hri.DEFAULT_PARAMS``
    (set ``emg_mu_max`` from a calibration trial on real data; 0 calibrates on a simulated
    subject of seed ``seed``); ``q0``: the start pose (the CLIK and the admittance start at
    its task point); ``dt``: the control period, s; ``nominal_scale``: M3's nominal model.
    ``step`` returns the saturated joint torque (4,)."""

    def __new__(
        cls,
        strategy: str,
        *,
        params: dict[str, float] | None = None,
        q0: ArrayLike | None = None,
        dt: float | None = None,
        nominal_scale: float | None = None,
        seed: int = 0,
    ) -> InteractionController: ...
    def step(
        self, t: float, q: ArrayLike, qd: ArrayLike, force: ArrayLike, emg: ArrayLike
    ) -> NDArray[np.float64]: ...
    @property
    def x_c(self) -> NDArray[np.float64]: ...
    @property
    def x_hat(self) -> NDArray[np.float64]: ...
    @property
    def q_c(self) -> NDArray[np.float64]: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def envelope(self) -> float: ...
