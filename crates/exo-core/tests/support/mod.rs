//! Set-ups shared by the integration tests: a binary that needs them declares `mod support;`
//! (unlike `common`, this module installs no allocator).
#![allow(dead_code, clippy::unwrap_used)]

use exo_core::control::{sampled, ContinuousController, Controller, PdGravity};
use exo_core::model::Plant;
use exo_core::model::SeaLeg;
use exo_core::reference::{
    FourierReference, GaitReference, JointTrajectory, LogRow, ReferenceSignal,
};
use exo_core::sim::{
    simulate, simulate_continuous, IdentitySensor, Integrator, Rk4, Ros2, RunSummary, Sensor,
    SimConfig, TrajectoryLog,
};
use exo_core::Result;
use nalgebra::{SVector, Vector2};

/// Paper 001's leg and gait (Table 2, the paper's reference), and the leg's state on the
/// reference at `t = 0` (springs deflected against gravity, `SeaLeg::state_on`).
pub fn leg_on_gait() -> (SeaLeg, FourierReference<2>, SVector<f64, 8>) {
    let plant = SeaLeg::paper();
    let gait = GaitReference::paper().build().unwrap();
    let r0 = gait.sample(0.0);
    let x0 = plant.state_on(&r0.q, &r0.qd);
    (plant, gait, x0)
}

/// A reference sample with no columns (a law that tracks a constant set in its gains).
#[derive(Debug, Clone, Copy)]
pub struct Zero;

impl LogRow for Zero {
    const WIDTH: usize = 0;
    fn append_row(&self, _out: &mut Vec<f64>) {}
}

/// The reference that is always [`Zero`].
pub struct NoReference;

impl ReferenceSignal for NoReference {
    type Sample = Zero;
    fn sample(&self, _t: f64) -> Zero {
        Zero
    }
}

/// A cascade of paper 001 run in continuous time (ROS2, 50 N m limit) on the paper's leg and
/// gait from its consistent start on the reference at `t = 0`: the summary and the log
/// (state rows `[x (8), x_c (10)]`, reference logged).
pub fn cascade_from_consistent_start<C>(law: &C, config: &SimConfig) -> (RunSummary, TrajectoryLog)
where
    C: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>,
{
    let (plant, gait, _) = leg_on_gait();
    let r0 = gait.sample(0.0);
    let x0 = law.consistent_start(0.0, &plant.state_on(&r0.q, &r0.qd), &SVector::zeros(), &r0);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 18, 2, 10);
    let summary = sea_leg_continuous(
        &plant,
        law,
        &gait,
        &mut Ros2::<18>::new(),
        &x0,
        config,
        &mut log,
    );
    (summary.unwrap(), log)
}

/// A continuous-time run of the cascade `law` on `plant` tracking `reference` from `x0`
/// (plant state; the law's states start as the engine starts them): 50 N m limit, written into
/// `log` (state rows `[x (8), x_c (10)]`).
pub fn sea_leg_continuous<C, R, I>(
    plant: &SeaLeg,
    law: &C,
    reference: &R,
    integrator: &mut I,
    x0: &SVector<f64, 8>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary>
where
    C: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>,
    R: ReferenceSignal<Sample = JointTrajectory<2>>,
    I: Integrator<18>,
{
    let limit = Vector2::repeat(50.0);
    simulate_continuous::<_, _, _, _, 8, 10, 2, 18>(
        plant, law, reference, integrator, x0, &limit, config, log,
    )
}

/// A sampled RK4 run of `controller` on `plant` tracking `reference` through `sensor` from
/// `x0`, limited to `u_limit`, into a fresh log sized for `config` (state, command and
/// reference widths from the types); it must not fail.
#[allow(clippy::too_many_arguments)]
pub fn rk4_run<P, C, R, S, const NX: usize, const NY: usize, const NU: usize>(
    plant: &P,
    controller: &mut C,
    reference: &R,
    sensor: &mut S,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    config: &SimConfig,
) -> (RunSummary, TrajectoryLog)
where
    P: Plant<NX, NU>,
    C: Controller<NY, NU, Reference = R::Sample>,
    R: ReferenceSignal,
    S: Sensor<NX, NY>,
{
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, NX, NU, R::Sample::WIDTH);
    let summary = simulate(
        plant, controller, reference, sensor, &mut Rk4, x0, u_limit, config, &mut log,
    );
    (summary.unwrap(), log)
}

/// Paper 001's leg and the paper's gait sampled at `t`.
pub fn leg_and_gait_at(t: f64) -> (SeaLeg, JointTrajectory<2>) {
    let (plant, gait, _) = leg_on_gait();
    (plant, gait.sample(t))
}

/// A sampled run of `controller` on `plant` tracking `reference` from `x0`: identity sensor,
/// RK4, 50 N m limit, written into `log`.
pub fn sea_leg_sampled<C, R>(
    plant: &SeaLeg,
    controller: &mut C,
    reference: &R,
    x0: &SVector<f64, 8>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary>
where
    C: Controller<8, 2, Reference = JointTrajectory<2>>,
    R: ReferenceSignal<Sample = JointTrajectory<2>>,
{
    let limit = Vector2::repeat(50.0);
    simulate(
        plant,
        controller,
        reference,
        &mut IdentitySensor,
        &mut Rk4,
        x0,
        &limit,
        config,
        log,
    )
}

/// The paper's PD+G ([`sea_leg_sampled`]) on the paper's leg and gait from the reference at
/// `t = 0`.
pub fn pd_gravity_on_gait(config: &SimConfig, log: &mut TrajectoryLog) -> Result<RunSummary> {
    let (plant, gait, x0) = leg_on_gait();
    let mut law = sampled(PdGravity::paper());
    sea_leg_sampled(&plant, &mut law, &gait, &x0, config, log)
}

/// The central difference of `f` along coordinate `i` of `q`,
/// `(f(q + h e_i) - f(q - h e_i)) / (2 h)` (a scalar, vector or matrix `f`).
pub fn partial<const N: usize, T, F>(q: &SVector<f64, N>, i: usize, h: f64, f: F) -> T
where
    T: core::ops::Sub<Output = T> + core::ops::Div<f64, Output = T>,
    F: Fn(&SVector<f64, N>) -> T,
{
    let (mut qp, mut qm) = (*q, *q);
    qp[i] += h;
    qm[i] -= h;
    (f(&qp) - f(&qm)) / (2.0 * h)
}

/// Paper 002's prescribed-performance law on the 4-joint arm: `form`, the paper's gains and
/// network, with the human term, limited to `tau_max` N m, the controller's model `model`.
pub fn ppc4(
    form: exo_core::control::PerformanceForm,
    model: exo_core::model::SerialArm<4>,
    tau_max: f64,
) -> exo_core::control::PrescribedPerformance<4, 16, 7> {
    use exo_core::papers::p002;
    exo_core::control::PrescribedPerformance::new(
        form,
        p002::ppc_gains(),
        model,
        p002::network().unwrap(),
        true,
        tau_max,
    )
    .unwrap()
}
