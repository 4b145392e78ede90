"""exoctl: control of rehabilitation exoskeletons and physical human-robot interaction.

The models, controllers, references and metrics live in an allocation-free Rust core
(``exoctl._core``); this package adds the Python API: keyword arguments with the papers'
defaults, result objects with numpy arrays, metrics tables, plots and the papers' studies.

Quick start::

    import exoctl
    leg = exoctl.SeaLeg()                      # paper 001, Table 2
    ref = exoctl.GaitReference()               # Winter gait, 6.2 s cycle
    ctl = exoctl.controllers.PdGravity.paper() # Table 4 gains
    res = exoctl.simulate(leg, ctl, ref, duration=6.2, dt=1e-3)
    print(res.metrics())

    import exoctl.data                        # SerialArm.from_urdf(path, base=..., tip=...)
    arm = exoctl.SerialArm.from_urdf(exoctl.data.knee_exo_urdf(), base="thigh_cuff", tip="foot")
    law = exoctl.controllers.PrescribedPerformance(model=arm.scaled(0.8))  # M3, 20 % light model
    swing = {"period": 4.0, "offset": -0.6, "sin": 0.2}                   # knee, rad
    run = exoctl.simulate(arm, law, swing, duration=5.0, q0=[-0.6])       # an ArmResult
    # exoctl.simulate(chain, exoctl.ChainLaw.pd_gravity(chain, kp=..., kd=...), ...) on a SeaChain

    exo = exoctl.HybridSitToStand()           # paper 000, FES + motor, sit-to-stand
    trial = exoctl.simulate_sit_to_stand(exo)  # MPC allocation with Clarabel
    trial.fes_share, trial.fatigue
"""

from __future__ import annotations

from exoctl import allocation, conditions, controllers, hri, hybrid, metrics, tune
from exoctl._core import (
    AdmittanceLoop,
    ChainLaw,
    GaitReference,
    HybridSitToStand,
    InvalidArgumentError,
    NonFiniteError,
    OutOfRangeError,
    PiecewiseReference,
    RunOutcome,
    RunStatus,
    SeaChain,
    SeaLeg,
    SerialArm,
    ShapeError,
    SolverError,
    TooLargeError,
    UnknownKeywordError,
    __version__,
    default_limits,
    get_limits,
    set_limits,
)
from exoctl._validate import RunStatusWarning
from exoctl.analysis import Linearization, linearize
from exoctl.arm import ArmResult, simulate_arm
from exoctl.chain import ChainResult, simulate_chain
from exoctl.hri import HriResult, process_emg, simulate_hri, simulate_hri_batch
from exoctl.hybrid import simulate_sit_to_stand
from exoctl.response import TimeResponse
from exoctl.simulation import (
    SeaLegResult,
    SimulationResult,
    simulate,
    simulate_batch,
    simulate_sea_leg,
    simulate_sea_leg_batch,
)

__all__ = [
    "AdmittanceLoop",
    "ArmResult",
    "ChainLaw",
    "ChainResult",
    "GaitReference",
    "HriResult",
    "HybridSitToStand",
    "InvalidArgumentError",
    "Linearization",
    "NonFiniteError",
    "OutOfRangeError",
    "PiecewiseReference",
    "RunOutcome",
    "RunStatus",
    "RunStatusWarning",
    "SeaChain",
    "SeaLeg",
    "SeaLegResult",
    "SerialArm",
    "ShapeError",
    "SimulationResult",
    "SolverError",
    "TimeResponse",
    "TooLargeError",
    "UnknownKeywordError",
    "__version__",
    "allocation",
    "conditions",
    "controllers",
    "default_limits",
    "get_limits",
    "hri",
    "hybrid",
    "linearize",
    "metrics",
    "process_emg",
    "set_limits",
    "simulate",
    "simulate_arm",
    "simulate_chain",
    "simulate_batch",
    "simulate_hri",
    "simulate_hri_batch",
    "simulate_sea_leg",
    "simulate_sea_leg_batch",
    "simulate_sit_to_stand",
    "tune",
]
