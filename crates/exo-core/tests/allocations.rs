//! No heap allocation in a plant derivative, a controller step, an integrator step, a reference
//! sample, a metric or a whole simulation run: counted by a global allocator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, Controller, CtSmc, CtSuperTwisting, Pid,
};
use exo_core::metrics;
use exo_core::papers::p002;
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use exo_core::sim::Ros2;
use exo_core::sim::{HeldInput, Integrator};
use nalgebra::Vector2;

mod common;
mod support;
use common::allocations;

#[test]
fn plant_derivative_does_not_allocate() {
    let plant = SeaLeg::new(SeaLegParams::paper_with_human()).unwrap();
    let x = plant.state_on(&Vector2::new(-1.3, -0.4), &Vector2::new(0.2, 0.1));
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..1000 {
            acc += plant.derivative(k as f64, &x, &Vector2::new(1.0, -1.0))[3];
        }
        acc
    });
    assert_eq!(n, 0);
}

/// Steps a sampled controller 1000 times along the gait and counts allocations.
fn step_allocations<C: Controller<8, 2, Reference = JointTrajectory<2>>>(
    mut controller: C,
) -> usize {
    let reference = GaitReference::paper().build().unwrap();
    let plant = SeaLeg::paper();
    let x = plant.state_on(&Vector2::new(-1.3, -0.4), &Vector2::new(0.1, -0.2));
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let r = reference.sample(t);
            acc += controller.step(t, &x, &r)[0];
        }
        controller.reset();
        acc
    });
    n
}

#[test]
fn every_controller_step_does_not_allocate() {
    assert_eq!(step_allocations(sampled(PdGravity::paper())), 0);
    assert_eq!(step_allocations(sampled(Pid::paper())), 0);
    assert_eq!(step_allocations(sampled(CtSmc::paper())), 0);
    assert_eq!(step_allocations(sampled(CtSuperTwisting::paper())), 0);
    assert_eq!(
        step_allocations(sampled(BacksteppingSuperTwisting::paper())),
        0
    );
}

#[test]
fn a_continuous_time_run_with_ros2_does_not_allocate() {
    let (plant, reference, x0) = support::leg_on_gait();
    let law = BacksteppingSuperTwisting::paper();
    let config = SimConfig::new(0.05, 1e-4);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 18, 2, 10);
    let mut integrator = Ros2::<18>::new();
    let (n, summary) = allocations(|| {
        support::sea_leg_continuous(
            &plant,
            &law,
            &reference,
            &mut integrator,
            &x0,
            &config,
            &mut log,
        )
    });
    assert_eq!(n, 0);
    assert_eq!(summary.unwrap().status, RunStatus::Completed);
}

#[test]
fn integrator_step_does_not_allocate() {
    let plant = SeaLeg::paper();
    let x = plant.state_on(&Vector2::new(-1.3, -0.4), &Vector2::zeros());
    let sys = HeldInput {
        plant: &plant,
        u: Vector2::new(2.0, 0.1),
    };
    let (n, _) = allocations(|| {
        let mut y = x;
        for k in 0..1000 {
            y = Rk4.step(&sys, k as f64 * 1e-3, &y, 1e-3);
        }
        y
    });
    assert_eq!(n, 0);
}

#[test]
fn a_whole_simulation_run_does_not_allocate() {
    let (plant, reference, x0) = support::leg_on_gait();
    let mut controller = sampled(PdGravity::paper());
    let config = SimConfig {
        control_period: 2e-3,
        ..SimConfig::new(2.0, 1e-3)
    };
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 8, 2, 10);
    let (n, summary) = allocations(|| {
        support::sea_leg_sampled(&plant, &mut controller, &reference, &x0, &config, &mut log)
    });
    assert_eq!(n, 0);
    assert_eq!(summary.unwrap().status, RunStatus::Completed);
    // Metrics on the log's strided columns do not allocate either.
    let rows = log.rows();
    let (n, _) = allocations(|| {
        let q = metrics::Column::new(&log.x, 8, 0, 0, rows).unwrap();
        let qr = metrics::Column::new(&log.r, 10, 0, 0, rows).unwrap();
        let tau = metrics::Column::new(&log.u, 2, 0, 0, rows).unwrap();
        let w = metrics::Column::new(&log.x, 8, 6, 0, rows).unwrap();
        metrics::mse(&qr, &q).unwrap()
            + metrics::peak_error(&qr, &q).unwrap()
            + metrics::jerk_index(1e-3, &q).unwrap()
            + metrics::peak_torque(&tau).unwrap()
            + metrics::peak_power(&tau, &w).unwrap()
            + metrics::phase_lag_deg(1e-3, &qr, &q, 6.2, Some(0.1)).unwrap()
    });
    assert_eq!(n, 0);
}

#[test]
fn a_two_rate_hardware_like_run_does_not_allocate() {
    use exo_core::papers::p001::simulate_multirate;
    use exo_core::sim::EncoderSensor;
    let (plant, reference, x0) = support::leg_on_gait();
    let law = CtSuperTwisting::paper();
    let config = SimConfig {
        control_period: 1.0 / 21.0,
        ..SimConfig::new(0.5, 1.0 / 2100.0)
    };
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 10, 2, 10);
    let mut sensor = EncoderSensor::<8>::sea_leg(4096.0, 1e-4, 7).unwrap();
    let mut integrator = Ros2::<10>::new();
    let (n, summary) = allocations(|| {
        simulate_multirate(
            &plant,
            &law,
            &reference,
            &mut sensor,
            &mut integrator,
            &x0,
            &Vector2::repeat(50.0),
            &config,
            &mut log,
        )
    });
    assert_eq!(n, 0);
    assert_eq!(summary.unwrap().control_samples, 11);
}

#[test]
fn serial_arm_dynamics_do_not_allocate() {
    use exo_core::model::SerialArm;
    use nalgebra::SVector;
    let arm = p002::panda4();
    let arm7 = SerialArm::panda7();
    let x = SVector::<f64, 8>::from_column_slice(&[0.1, 0.3, -0.2, 1.5, 0.4, -0.3, 0.2, 0.1]);
    let x7 = SVector::<f64, 14>::from_fn(|i, _| 0.1 * i as f64 - 0.5);
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            acc += arm.derivative(k as f64, &x, &SVector::<f64, 4>::repeat(1.0))[5];
            acc += arm7.derivative(k as f64, &x7, &SVector::<f64, 7>::repeat(1.0))[9];
            acc += arm.jacobian(&x.fixed_rows::<4>(0).into_owned())[(0, 1)];
            acc += arm.forward_kinematics(&x.fixed_rows::<4>(0).into_owned()).0[2];
        }
        acc
    });
    assert_eq!(n, 0);
}

#[test]
fn paper002_controller_steps_do_not_allocate() {
    use exo_core::control::{PpcGains, PrescribedPerformance};
    use exo_core::model::SerialArm;
    use nalgebra::SVector;
    let arm = p002::panda4();
    let mut m1 = p002::m1(arm);
    let mut m3 = support::ppc4(p002::m3_form(), arm, 85.0);
    let mut m2 = support::ppc4(p002::m2_form(), arm, 85.0);
    let mut m7 = PrescribedPerformance::<7, 28, 7>::new(
        p002::m3_form(),
        PpcGains::uniform(10.0, 30.0, 12.0, 0.01, 1.0),
        SerialArm::panda7(),
        p002::network().unwrap(),
        true,
        85.0,
    )
    .unwrap();
    let x = SVector::<f64, 8>::from_column_slice(&[0.0, 0.3, 0.0, 1.57, 0.1, 0.0, -0.1, 0.0]);
    let x7 = SVector::<f64, 14>::from_fn(|i, _| 0.05 * i as f64);
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let r = JointTrajectory::hold(SVector::<f64, 4>::from([0.3, 0.3, -0.3, 1.87]));
            let r7 = JointTrajectory::hold(SVector::<f64, 7>::repeat(0.2));
            acc += m1.step(t, &x, &r)[0] + m2.step(t, &x, &r)[1] + m3.step(t, &x, &r)[2];
            acc += m7.step(t, &x7, &r7)[3];
        }
        m3.reset();
        acc
    });
    assert_eq!(n, 0);
}

/// A seven-joint series-elastic chain (the Panda's links behind springs): its derivative and
/// the PD+G and PID evaluations on it allocate nothing.
#[test]
fn sea_chain_derivative_and_laws_do_not_allocate() {
    use exo_core::control::{ContinuousController, PdGravity, PdGravityGains, PidGains};
    use exo_core::model::{SeaActuators, SeaChain, SerialArm};
    use nalgebra::SVector;
    let chain = SeaChain::with_actuators(
        SerialArm::panda7(),
        SeaActuators::uniform(2000.0, 0.05, 2.0, 80.0),
    )
    .unwrap();
    let pd = PdGravity::new(PdGravityGains::repeat(100.0, 5.0, 5.0), chain, 80.0).unwrap();
    let pid = Pid::new(PidGains::<7>::repeat(100.0, 10.0, 5.0), 80.0).unwrap();
    let x = SVector::<f64, 28>::from_fn(|i, _| 0.05 * i as f64 - 0.6);
    let r = JointTrajectory::hold(SVector::<f64, 7>::repeat(0.2));
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            acc += chain.derivative(k as f64, &x, &SVector::<f64, 7>::repeat(1.0))[20];
            acc += pd.evaluate(0.0, &x, &SVector::zeros(), &r).0[3];
            acc += pid.evaluate(0.0, &x, &SVector::repeat(0.1), &r).1[2];
        }
        acc
    });
    assert_eq!(n, 0);
}

/// The cascaded laws on the same seven-joint chain (filter and Levant realisations, explicit
/// and implicit terms, BS-ST-SMC's `C(q, q') V` by polarisation), sampled as in a device loop:
/// no allocation.
#[test]
fn chain_cascade_steps_do_not_allocate() {
    use exo_core::control::{
        BacksteppingSuperTwistingGains, Discretisation, MotorReference, SeaChainCascade,
    };
    use exo_core::model::{SeaActuators, SeaChain, SerialArm};
    use nalgebra::SVector;
    let chain = SeaChain::with_actuators(
        SerialArm::panda7(),
        SeaActuators::uniform(2000.0, 0.05, 2.0, 80.0),
    )
    .unwrap();
    let limit = SVector::<f64, 7>::repeat(80.0);
    let ct = SeaChainCascade::new(
        exo_core::control::CtSmcGains {
            k: SVector::repeat(2.0),
            lambda: SVector::repeat(20.0),
            phi: 0.05,
            motor: exo_core::control::MotorLoopGains {
                kp: SVector::repeat(500.0),
                kv: SVector::repeat(10.0),
            },
        },
        chain,
        &limit,
    )
    .unwrap()
    .with_realisation(MotorReference::levant(2, 1e3).unwrap())
    .unwrap();
    let bs = SeaChainCascade::new(
        BacksteppingSuperTwistingGains::<7>::repeat(2.0, 20.0, 50.0, 100.0),
        chain,
        &limit,
    )
    .unwrap()
    .with_discretisation(Discretisation::implicit(1e-3).unwrap())
    .unwrap();
    let mut ct = sampled(ct);
    let mut bs = sampled(bs);
    let r = JointTrajectory::hold(SVector::<f64, 7>::repeat(0.2));
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let x = SVector::<f64, 28>::from_fn(|i, _| 0.05 * i as f64 - 0.6 + 1e-3 * t);
            acc += ct.step(t, &x, &r)[3];
            acc += bs.step(t, &x, &r)[5];
        }
        acc
    });
    assert_eq!(n, 0);
}

/// A chain of `N` identical links (DH, every other joint twisted), as the any-N arm laws see it.
fn dh_chain<const N: usize>() -> exo_core::model::SerialArm<N> {
    use exo_core::model::serial_arm::{DhConvention, DhLink};
    use exo_core::model::{SerialArm, SerialArmParams};
    use nalgebra::Vector3;
    let table: [DhLink; N] = core::array::from_fn(|i| DhLink {
        a: if i == 0 { 0.0 } else { 0.3 },
        alpha: 0.5 * (i % 2) as f64,
        mass: 1.0,
        com: Vector3::new(0.15, 0.0, 0.0),
        inertia: nalgebra::Matrix3::identity() * 0.01,
        ..DhLink::default()
    });
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let params =
        SerialArmParams::from_dh(&table, DhConvention::Modified, gravity, Vector3::zeros());
    SerialArm::new(params).unwrap()
}

/// M1 and M2/M3 through the `Controller` trait on arms of 1, 2, 5 and 7 joints (the device
/// loop's `step`), every network size on one of them.
#[test]
fn arm_law_steps_on_any_arm_do_not_allocate() {
    use exo_core::control::{ArmPdGravity, PpcNodes, PpcSettings};
    use nalgebra::SVector;
    fn laws<const N: usize, const L: usize>(
        nodes: usize,
    ) -> (ArmPdGravity<N>, PpcNodes<N, L>, PpcNodes<N, L>) {
        let arm = dh_chain::<N>();
        let pd = ArmPdGravity::new(SVector::repeat(50.0), SVector::repeat(5.0), arm, 85.0);
        let m3 = PpcSettings {
            nodes,
            ..p002::ppc_settings::<N>("predefined").unwrap()
        };
        let m2 = PpcSettings {
            nodes,
            ..p002::ppc_settings::<N>("shifted").unwrap()
        };
        (pd.unwrap(), m3.build(arm).unwrap(), m2.build(arm).unwrap())
    }
    let (mut pd1, mut m3_1, mut m2_1) = laws::<1, 4>(3);
    let (mut pd2, mut m3_2, mut m2_2) = laws::<2, 8>(15);
    let (mut pd5, mut m3_5, mut m2_5) = laws::<5, 20>(7);
    let (mut pd7, mut m3_7, mut m2_7) = laws::<7, 28>(7);
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            macro_rules! steps {
                ($nx:literal, $n:literal, $($law:ident),+) => {{
                    let y = SVector::<f64, $nx>::from_fn(|i, _| 0.05 * i as f64 - 0.1);
                    let r = JointTrajectory::hold(SVector::<f64, $n>::repeat(0.2));
                    $(acc += $law.step(t, &y, &r)[0];)+
                }};
            }
            steps!(2, 1, pd1, m3_1, m2_1);
            steps!(4, 2, pd2, m3_2, m2_2);
            steps!(10, 5, pd5, m3_5, m2_5);
            steps!(14, 7, pd7, m3_7, m2_7);
        }
        m3_7.reset();
        acc
    });
    assert_eq!(n, 0);
}

/// The admittance loop around M1 on the seven-joint Panda: a step allocates nothing.
#[test]
fn admittance_loop_step_does_not_allocate() {
    use exo_core::control::ArmPdGravity;
    use exo_core::interaction::{AdmittanceLoop, AdmittanceSettings, Damping};
    use exo_core::model::SerialArm;
    use nalgebra::{SVector, Vector2};
    let arm = SerialArm::panda7();
    let pd = ArmPdGravity::new(SVector::repeat(100.0), SVector::repeat(10.0), arm, 80.0).unwrap();
    let q0 = SVector::<f64, 7>::from_column_slice(&[0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]);
    let settings = AdmittanceSettings {
        mass: Vector2::repeat(1.0),
        damping: Damping::Constant(Vector2::repeat(80.0)),
        stiffness: Vector2::repeat(100.0),
        clik_gain: 50.0,
        period: 1e-3,
        q0,
    };
    let mut l = AdmittanceLoop::<7, 14, _>::new(arm, pd, settings).unwrap();
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            let force = Vector2::new(2.0, -1.0 + 0.01 * k as f64);
            acc += l.step(k as f64 * 1e-3, &q0, &SVector::zeros(), &force)[2];
        }
        acc
    });
    assert_eq!(n, 0);
}

/// The arm's dynamics one by one (CRBA mass matrix, Cholesky forward dynamics, RNEA and its
/// gravity / bias / Coriolis passes) on a URDF arm, whose joints are placed frames.
#[test]
fn serial_arm_crba_and_rnea_do_not_allocate() {
    use exo_core::model::UrdfChain;
    use nalgebra::SVector;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/urdf");
    let text = std::fs::read_to_string(dir.join("panda.urdf")).unwrap();
    let arm = UrdfChain::parse(&text, "panda_link0", "panda_link8")
        .unwrap()
        .arm::<7>()
        .unwrap();
    let (n, _) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..200 {
            let q = SVector::<f64, 7>::from_fn(|i, _| 0.1 * (i + k) as f64 - 0.5);
            let qd = SVector::<f64, 7>::repeat(0.3);
            acc += arm.mass_matrix(&q)[(2, 5)];
            acc += arm.forward_dynamics(&q, &qd, &qd).map_or(0.0, |a| a[3]);
            acc += arm.rnea(&q, &qd, &qd, 1.0)[1];
            acc += arm.gravity(&q)[2] + arm.bias(&q, &qd)[4] + arm.coriolis(&q, &qd)[6];
        }
        acc
    });
    assert_eq!(n, 0);
}
