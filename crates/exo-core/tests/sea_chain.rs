//! Series elastic actuation on any chain (`SeaChain`): paper 001's leg is its preset, an arm
//! from a DH table gives the same leg, energy is conserved, laws run on any size.
#![allow(clippy::unwrap_used)]

use exo_core::control::{ContinuousController, PdGravity, PdGravityGains, Pid, PidGains};
use exo_core::model::sea_chain::split_chain;
use exo_core::model::{
    DhConvention, DhLink, Plant, SeaActuators, SeaChain, SeaLeg, SeaLegParams, SerialArm,
    SerialArmParams,
};
use exo_core::reference::{FourierReference, ReferenceSignal};
use exo_core::sim::{simulate_continuous, Rk4, RunStatus, SimConfig, TrajectoryLog};
use nalgebra::{Matrix3, SVector, Vector3};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// A planar chain in modified DH (joint axes z, gravity along -y, so that `q_1` is measured
/// from the horizontal as in paper 001's eq. (4)).
fn planar<const N: usize>(l: [f64; N], lc: [f64; N], m: [f64; N], izz: [f64; N]) -> SerialArm<N> {
    let rows: [DhLink; N] = std::array::from_fn(|i| DhLink {
        a: if i == 0 { 0.0 } else { l[i - 1] },
        alpha: 0.0,
        d: 0.0,
        offset: 0.0,
        mass: m[i],
        com: Vector3::new(lc[i], 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(izz[i], izz[i], izz[i])),
    });
    let tool = Vector3::new(l[N - 1], 0.0, 0.0);
    let gravity = Vector3::new(0.0, -9.81, 0.0);
    SerialArm::new(SerialArmParams::from_dh(
        &rows,
        DhConvention::Modified,
        gravity,
        tool,
    ))
    .unwrap()
}

fn leg_actuators(p: &SeaLegParams) -> SeaActuators<2> {
    SeaActuators {
        stiffness: p.k,
        motor_inertia: p.j,
        motor_damping: p.b,
        link_damping: p.link_damping,
        torque_limit: SVector::repeat(p.tau_rated),
    }
}

/// Paper 001's leg (closed-form eq. (2)-(4)) and the same masses and lengths as a DH arm under
/// the same actuators: the state derivatives agree to rounding at states across the range.
#[test]
fn the_paper_leg_is_a_sea_chain_on_the_equivalent_dh_arm() {
    let mut p = SeaLegParams::paper();
    p.link_damping = SVector::from([0.3, 0.2]);
    let leg = SeaLeg::new(p).unwrap();
    let arm = planar([p.l1, p.l2], [p.lc1, p.lc2], [p.m1, p.m2], [p.i1, p.i2]);
    let chain = SeaChain::with_actuators(arm, leg_actuators(&p)).unwrap();
    for k in 0..50 {
        let s = k as f64;
        let x = SVector::<f64, 8>::from_fn(|i, _| (1.3 * s + 0.7 * i as f64).sin() * 1.5);
        let tau = SVector::<f64, 2>::new((0.4 * s).cos() * 20.0, (0.9 * s).sin() * 10.0);
        let a = leg.derivative(0.0, &x, &tau);
        let b = chain.derivative(0.0, &x, &tau);
        for i in 0..8 {
            assert!(
                close(a[i], b[i], 1e-10),
                "state {k}, entry {i}: {} vs {}",
                a[i],
                b[i]
            );
        }
        assert!(close(leg.energy(&x), chain.energy(&x), 1e-12));
    }
}

/// On the state `state_on(q, 0)` with `tau = K (q_m - q)`, the chain is at rest.
#[test]
fn state_on_holds_a_chain_against_gravity() {
    let arm = planar(
        [0.4, 0.35, 0.2],
        [0.2, 0.15, 0.1],
        [3.0, 2.0, 1.0],
        [0.05, 0.03, 0.01],
    );
    let chain =
        SeaChain::with_actuators(arm, SeaActuators::uniform(300.0, 0.02, 0.1, 80.0)).unwrap();
    let q = SVector::<f64, 3>::new(0.4, -0.6, 0.9);
    let x = chain.state_on(&q, &SVector::zeros());
    let tau = chain.spring_torque(&x);
    let xd = chain.derivative(0.0, &x, &tau);
    assert!(xd.amax() < 1e-12, "{xd}");
}

/// Undamped and unforced (`tau` holds the motors' spring reaction, so no work enters), a
/// three-joint chain keeps its energy to the integrator's accuracy.
#[test]
fn an_undamped_chain_conserves_energy() {
    let arm = planar(
        [0.4, 0.35, 0.2],
        [0.2, 0.15, 0.1],
        [3.0, 2.0, 1.0],
        [0.05, 0.03, 0.01],
    );
    let chain =
        SeaChain::with_actuators(arm, SeaActuators::uniform(300.0, 0.02, 0.0, 80.0)).unwrap();
    let mut x = chain.state_on(&SVector::<f64, 3>::new(0.4, -0.6, 0.9), &SVector::zeros());
    x[9] += 0.05; // a motor off its equilibrium: the spring and the links start moving
    let e0 = chain.energy(&x);
    let dt = 1e-4;
    let zero = SVector::<f64, 3>::zeros();
    let f = |x: &SVector<f64, 12>| chain.derivative(0.0, x, &zero);
    for _ in 0..10_000 {
        let k1 = f(&x);
        let k2 = f(&(x + k1 * (dt / 2.0)));
        let k3 = f(&(x + k2 * (dt / 2.0)));
        let k4 = f(&(x + k3 * dt));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    let drift = (chain.energy(&x) - e0).abs() / e0.abs().max(1e-9);
    assert!(drift < 1e-8, "relative energy drift {drift:e} over 1 s");
}

fn sine_reference<const N: usize>(amplitude: f64) -> FourierReference<N> {
    FourierReference::new(
        2.0,
        SVector::from_fn(|i, _| 0.2 - 0.1 * i as f64),
        vec![SVector::zeros()],
        vec![SVector::from_fn(|i, _| amplitude / (1.0 + i as f64))],
    )
    .unwrap()
}

fn tracking_rmse<const NX: usize, const N: usize, const NC: usize, const NA: usize, C>(
    chain: &SeaChain<N, SerialArm<N>>,
    law: &C,
    reference: &FourierReference<N>,
    x0: &SVector<f64, NX>,
) -> f64
where
    SeaChain<N, SerialArm<N>>: Plant<NX, N>,
    C: ContinuousController<NX, N, NC, Reference = exo_core::reference::JointTrajectory<N>>,
{
    let config = SimConfig::new(4.0, 1e-4);
    let rows = config.counts().unwrap().rows;
    let mut log = TrajectoryLog::try_new(rows, NA, N, 0).unwrap();
    let limit = chain.actuators().torque_limit;
    let summary = simulate_continuous::<_, _, _, _, NX, NC, N, NA>(
        chain, law, reference, &mut Rk4, x0, &limit, &config, &mut log,
    )
    .unwrap();
    assert_eq!(summary.status, RunStatus::Completed);
    // RMSE over the last half, where the start transient has died out.
    let (mut sum, mut n) = (0.0, 0);
    for row in rows / 2..summary.rows {
        let r = reference.sample(log.t[row]);
        let z = &log.x[row * NA..(row + 1) * NA];
        let (q, _, _, _) = split_chain::<N, NX>(&SVector::<f64, NX>::from_fn(|i, _| z[i]));
        sum += (r.q - q).norm_squared();
        n += N;
    }
    (sum / n as f64).sqrt()
}

/// PD+G and PID track a sine on a three-joint chain (a case no paper has): the RMSE over the
/// last two seconds is below 0.05 rad for sines of 0.3, 0.15 and 0.1 rad (an untuned set,
/// kp 600 kd 20 with b = 3, gives 0.18 rad).
#[test]
fn pd_gravity_and_pid_track_on_a_three_joint_chain() {
    let arm = planar(
        [0.4, 0.35, 0.2],
        [0.2, 0.15, 0.1],
        [3.0, 2.0, 1.0],
        [0.05, 0.03, 0.01],
    );
    // Link-side PD (which the paper's PD+G and PID are) on one elastic joint of link inertia
    // I and motor inertia J is stable only for kp < K and kd < (b + D_m) I / J (Routh on
    // J I s^4 + b I s^3 + K (J + I) s^2 + K (b + kd) s + K kp): the last link has I = J here,
    // so the motors need damping (b = 10) and PD+G its motor-side term.
    let chain =
        SeaChain::with_actuators(arm, SeaActuators::uniform(3000.0, 0.02, 10.0, 80.0)).unwrap();
    let reference = sine_reference::<3>(0.3);
    let r0 = reference.sample(0.0);
    let x0 = chain.state_on(&r0.q, &r0.qd);
    let pd = PdGravity::new(PdGravityGains::repeat(600.0, 20.0, 20.0), chain, 80.0).unwrap();
    let pd_rmse = tracking_rmse::<12, 3, 0, 12, _>(&chain, &pd, &reference, &x0);
    let pid = Pid::new(PidGains::repeat(600.0, 200.0, 5.0), 80.0).unwrap();
    let pid_rmse = tracking_rmse::<12, 3, 3, 15, _>(&chain, &pid, &reference, &x0);
    eprintln!("RMSE over the last 2 s: PD+G {pd_rmse:e} rad, PID {pid_rmse:e} rad");
    assert!(pd_rmse < 0.05, "PD+G RMSE {pd_rmse}");
    assert!(pid_rmse < 0.05, "PID RMSE {pid_rmse}");
}

/// The same gain on every joint given by `repeat` or per joint: the same law.
#[test]
fn repeated_and_per_joint_gains_are_the_same_law() {
    let a = PdGravityGains::<4>::repeat(100.0, 5.0, 0.0);
    let b = PdGravityGains {
        kp: SVector::<f64, 4>::repeat(100.0),
        kd: SVector::repeat(5.0),
        motor_damping: SVector::zeros(),
    };
    assert_eq!(a, b);
}

#[test]
fn bad_actuators_and_gains_name_the_argument() {
    let mut a = SeaActuators::<3>::uniform(300.0, 0.02, 0.1, 80.0);
    a.stiffness[1] = 0.0;
    let arm = planar(
        [0.4, 0.35, 0.2],
        [0.2, 0.15, 0.1],
        [3.0, 2.0, 1.0],
        [0.05, 0.03, 0.01],
    );
    let err = SeaChain::with_actuators(arm, a).unwrap_err().to_string();
    assert!(err.contains("stiffness"), "{err}");
    let mut a = SeaActuators::<3>::uniform(300.0, 0.02, 0.1, 80.0);
    a.motor_damping[2] = f64::NAN;
    let err = SeaChain::with_actuators(arm, a).unwrap_err().to_string();
    assert!(err.contains("motor_damping"), "{err}");
    let chain =
        SeaChain::with_actuators(arm, SeaActuators::uniform(300.0, 0.02, 0.1, 80.0)).unwrap();
    let mut g = PdGravityGains::<3>::repeat(1.0, 1.0, 0.0);
    g.kd[0] = -1.0;
    let err = PdGravity::new(g, chain, 80.0).unwrap_err().to_string();
    assert!(err.contains("kd"), "{err}");
    let err = Pid::new(PidGains::<3>::repeat(1.0, 1.0, 1.0), 0.0)
        .unwrap_err()
        .to_string();
    assert!(err.contains("tau_max"), "{err}");
}

/// The general joint run on a chain: the torque never exceeds a joint's `effort`, a swing past
/// a position limit is reported as `left_envelope`, and within limits the run completes.
#[test]
fn the_joint_run_clips_to_effort_and_reports_the_joint_limits() {
    use exo_core::control::sampled;
    use exo_core::model::JointLimits;
    use exo_core::sim::{run_joint_tracking, JointRunSpec, RunChecks};
    let arm = planar([0.4], [0.2], [3.0], [0.05]);
    let limits = [JointLimits {
        position: (-0.5, 0.5),
        effort: 20.0,
        ..JointLimits::NONE
    }];
    let arm = arm.with_limits(limits).unwrap();
    let chain =
        SeaChain::with_actuators(arm, SeaActuators::uniform(3000.0, 0.02, 10.0, 80.0)).unwrap();
    let run = |amplitude: f64| {
        let reference = FourierReference::<1>::new(
            2.0,
            SVector::zeros(),
            vec![SVector::zeros()],
            vec![SVector::repeat(amplitude)],
        )
        .unwrap();
        let law = PdGravity::new(PdGravityGains::repeat(600.0, 20.0, 20.0), chain, 80.0).unwrap();
        let mut law = sampled(law);
        let spec = JointRunSpec::<1, 4> {
            duration: 2.0,
            dt: 1e-3,
            x0: chain.state_on(
                &SVector::zeros(),
                &SVector::repeat(amplitude * std::f64::consts::PI),
            ),
            u_limit: SVector::repeat(80.0),
            log_every: 1,
            checks: RunChecks::default(),
        };
        run_joint_tracking(&chain, &mut law, &reference, chain.links().limits(), &spec).unwrap()
    };
    let within = run(0.3);
    assert_eq!(within.summary.status, RunStatus::Completed);
    assert_eq!(within.u_limit, vec![20.0]);
    assert!(within.log.u.iter().all(|u| u.abs() <= 20.0));
    let beyond = run(0.7);
    assert!(
        matches!(beyond.summary.status, RunStatus::LeftEnvelope { t } if t > 0.1 && t < 0.5),
        "{:?}",
        beyond.summary.status
    );
}
