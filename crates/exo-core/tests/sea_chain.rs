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

mod cascades {
    //! Paper 001's cascaded laws on chains (`control::chain_cascade`).
    use super::*;
    use exo_core::control::{
        sampled, BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, ChainCascadeGains,
        CtSmc, CtSmcGains, CtSuperTwisting, CtSuperTwistingGains, Discretisation, MotorLoopGains,
        MotorReference, SeaChainCascade,
    };
    use exo_core::model::sea_chain::ChainLinks;
    use exo_core::reference::JointTrajectory;
    use exo_core::sim::{run_joint_tracking, JointRunSpec, RunChecks};

    /// A point of a smooth reference and a state near it (the torques stay inside 50 N m).
    fn sample_point(k: usize) -> (SVector<f64, 8>, SVector<f64, 10>, JointTrajectory<2>) {
        let s = k as f64;
        let r = JointTrajectory {
            q: SVector::from([0.4 * (0.3 * s).sin(), -0.5 + 0.3 * (0.7 * s).cos()]),
            qd: SVector::from([0.8 * (0.5 * s).cos(), 0.6 * (1.1 * s).sin()]),
            qdd: SVector::from([1.5 * (0.9 * s).sin(), -1.2 * (0.4 * s).cos()]),
            qddd: SVector::zeros(),
            qdddd: SVector::zeros(),
        };
        let x = SVector::<f64, 8>::from_fn(|i, _| {
            let base = [
                r.q[0], r.q[1], r.qd[0], r.qd[1], r.q[0], r.q[1], r.qd[0], r.qd[1],
            ][i];
            base + 0.01 * (1.7 * s + 0.9 * i as f64).sin()
        });
        let xc = SVector::<f64, 10>::from_fn(|i, _| {
            0.05 * (0.6 * s + 1.3 * i as f64).cos()
                + x[4 + (i % 2)] * f64::from(u8::from(i == 2 || i == 6))
        });
        (x, xc, r)
    }

    fn assert_same<const NC: usize>(
        label: &str,
        a: &(SVector<f64, 2>, SVector<f64, NC>),
        b: &(SVector<f64, 2>, SVector<f64, NC>),
    ) {
        for i in 0..2 {
            assert!(
                close(a.0[i], b.0[i], 1e-9),
                "{label} torque {i}: {} vs {}",
                a.0[i],
                b.0[i]
            );
        }
        for i in 0..NC {
            assert!(
                close(a.1[i], b.1[i], 1e-9),
                "{label} rate {i}: {} vs {}",
                a.1[i],
                b.1[i]
            );
        }
    }

    /// Compares a leg law with the chain law of the same gains on the leg and on the
    /// equivalent DH arm (Christoffel `C(q, q') V` by polarisation in the RNEA), with the same
    /// realisation: one implementation of the formulas, up to rounding.
    fn same_law_three_ways<G, L>(
        label: &str,
        gains: G,
        leg_law: L,
        realisation: MotorReference,
        discretisation: Discretisation,
    ) where
        G: ChainCascadeGains<2>,
        L: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>,
        SeaChainCascade<2, exo_core::model::LegLinks, G>:
            ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>,
        SeaChainCascade<2, SerialArm<2>, G>:
            ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>,
    {
        let p = SeaLegParams::paper();
        let limit = SVector::<f64, 2>::repeat(50.0);
        let on_leg = SeaChainCascade::new(gains, SeaLeg::paper(), &limit)
            .unwrap()
            .with_realisation(realisation)
            .unwrap()
            .with_discretisation(discretisation)
            .unwrap();
        let arm = planar([p.l1, p.l2], [p.lc1, p.lc2], [p.m1, p.m2], [p.i1, p.i2]);
        let dh = SeaChain::with_actuators(arm, leg_actuators(&p)).unwrap();
        let on_arm = SeaChainCascade::new(gains, dh, &limit)
            .unwrap()
            .with_realisation(realisation)
            .unwrap()
            .with_discretisation(discretisation)
            .unwrap();
        for k in 0..40 {
            let (x, xc, r) = sample_point(k);
            let leg = leg_law.evaluate(0.0, &x, &xc, &r);
            assert_same(
                &format!("{label} leg law vs chain law, point {k}"),
                &leg,
                &on_leg.evaluate(0.0, &x, &xc, &r),
            );
            assert_same(
                &format!("{label} leg vs DH arm, point {k}"),
                &leg,
                &on_arm.evaluate(0.0, &x, &xc, &r),
            );
            let started = leg_law.start_states(0.0, &x, &xc, &r);
            let ours = on_leg.start_states(0.0, &x, &xc, &r);
            for i in 0..10 {
                assert!(close(started[i], ours[i], 1e-12), "{label} start state {i}");
            }
        }
    }

    #[test]
    fn the_chain_cascades_are_the_leg_laws_on_the_leg() {
        let filter = MotorReference::command_filter(2, 2.0e4).unwrap();
        let levant = MotorReference::levant(2, 1.0e4).unwrap();
        for realisation in [filter, levant] {
            same_law_three_ways(
                "CT-SMC",
                CtSmcGains::paper(),
                CtSmc::paper().with_realisation(realisation).unwrap(),
                realisation,
                Discretisation::Explicit,
            );
            same_law_three_ways(
                "CT-ST-SMC",
                CtSuperTwistingGains::paper(),
                CtSuperTwisting::paper()
                    .with_realisation(realisation)
                    .unwrap(),
                realisation,
                Discretisation::Explicit,
            );
            same_law_three_ways(
                "BS-ST-SMC",
                BacksteppingSuperTwistingGains::paper(),
                BacksteppingSuperTwisting::paper()
                    .with_realisation(realisation)
                    .unwrap(),
                realisation,
                Discretisation::Explicit,
            );
        }
        let implicit = Discretisation::implicit(1e-3).unwrap();
        same_law_three_ways(
            "CT-ST-SMC implicit",
            CtSuperTwistingGains::paper(),
            CtSuperTwisting::paper()
                .with_realisation(filter)
                .unwrap()
                .with_discretisation(implicit)
                .unwrap(),
            filter,
            implicit,
        );
    }

    /// `M a + C(q, q') v + g` of a DH arm equals the leg's closed form with `v != q'`.
    #[test]
    fn rigid_torque_with_another_velocity_matches_the_closed_form() {
        let p = SeaLegParams::paper();
        let arm = planar([p.l1, p.l2], [p.lc1, p.lc2], [p.m1, p.m2], [p.i1, p.i2]);
        let leg = SeaLeg::paper();
        for k in 0..30 {
            let s = k as f64;
            let v = |w: f64| SVector::<f64, 2>::new((w * s).sin() * 2.0, (0.7 * w * s).cos());
            let (q, qd, vv, a) = (v(0.3), v(1.1), v(2.3), v(0.9));
            let dh = ChainLinks::rigid_torque(&arm, &q, &qd, &vv, &a);
            let closed = ChainLinks::rigid_torque(leg.links(), &q, &qd, &vv, &a);
            for i in 0..2 {
                assert!(
                    close(dh[i], closed[i], 1e-10),
                    "{k}/{i}: {} vs {}",
                    dh[i],
                    closed[i]
                );
            }
        }
    }

    fn three_joint_chain() -> SeaChain<3, SerialArm<3>> {
        let arm = planar(
            [0.4, 0.35, 0.2],
            [0.2, 0.15, 0.1],
            [3.0, 2.0, 1.0],
            [0.05, 0.03, 0.01],
        );
        SeaChain::with_actuators(arm, SeaActuators::uniform(300.0, 0.02, 1.0, 80.0)).unwrap()
    }

    fn motor_loop() -> MotorLoopGains<3> {
        // J e'' + Kv e' + Kp e = 0 with a double pole at -300 rad/s for J = 0.02.
        MotorLoopGains {
            kp: SVector::repeat(0.02 * 300.0 * 300.0),
            kv: SVector::repeat(2.0 * 0.02 * 300.0),
        }
    }

    /// Each cascade tracks a sine on a three-joint chain in continuous time (RK4 at 0.1 ms).
    #[test]
    fn the_cascades_track_on_a_three_joint_chain() {
        let chain = three_joint_chain();
        let reference = sine_reference::<3>(0.3);
        let r0 = reference.sample(0.0);
        let limit = SVector::<f64, 3>::repeat(80.0);
        let ct = SeaChainCascade::new(
            CtSmcGains {
                k: SVector::repeat(2.0),
                lambda: SVector::repeat(20.0),
                phi: 0.05,
                motor: motor_loop(),
            },
            chain,
            &limit,
        )
        .unwrap();
        let st = SeaChainCascade::new(
            CtSuperTwistingGains {
                k1: SVector::repeat(1.0),
                k2: SVector::repeat(5.0),
                lambda: SVector::repeat(20.0),
                sqrt_floor: 1e-6,
                motor: motor_loop(),
                feedforward: exo_core::control::SwitchingFeedforward::ValueOnly,
            },
            chain,
            &limit,
        )
        .unwrap();
        let bs = SeaChainCascade::new(
            BacksteppingSuperTwistingGains::<3> {
                kd: SVector::repeat(2.0),
                lambda: SVector::repeat(20.0),
                k1: SVector::repeat(50.0),
                k2: SVector::repeat(100.0),
            },
            chain,
            &limit,
        )
        .unwrap();
        // Continuous time: a fast filter (5e3 rad/s; RK4 at 0.1 ms, w dt = 0.5).
        let fast = MotorReference::command_filter(2, 5.0e3).unwrap();
        let (ct_fast, st_fast, bs_fast) = (
            ct.with_realisation(fast).unwrap(),
            st.with_realisation(fast).unwrap(),
            bs.with_realisation(fast).unwrap(),
        );
        let x0 = chain.state_on(&r0.q, &r0.qd);
        let rmse = [
            tracking_rmse::<12, 3, 15, 27, _>(
                &chain,
                &ct_fast,
                &reference,
                &ct_fast.consistent_start(0.0, &x0, &ct_fast.initial_state(), &r0),
            ),
            tracking_rmse::<12, 3, 15, 27, _>(
                &chain,
                &st_fast,
                &reference,
                &st_fast.consistent_start(0.0, &x0, &st_fast.initial_state(), &r0),
            ),
            tracking_rmse::<12, 3, 15, 27, _>(
                &chain,
                &bs_fast,
                &reference,
                &bs_fast.consistent_start(0.0, &x0, &bs_fast.initial_state(), &r0),
            ),
        ];
        eprintln!(
            "RMSE over the last 2 s: CT-SMC {:e}, CT-ST-SMC {:e}, BS-ST-SMC {:e} rad",
            rmse[0], rmse[1], rmse[2]
        );
        // Measured: 5.1e-3, 2.2e-2 (the explicit super-twisting term chatters) and 5.1e-4 rad.
        for ((name, e), bound) in ["CT-SMC", "CT-ST-SMC", "BS-ST-SMC"]
            .iter()
            .zip(rmse)
            .zip([1e-2, 0.05, 1e-3])
        {
            assert!(e < bound, "{name}: RMSE {e}");
        }

        // Sampled at 1 kHz (the device loop and `simulate_chain`) with the default realisation
        // (a filter at 1000 rad/s, whose lag the spring turns into torque error), the same
        // laws track as PD+G does on such a chain (0.025 rad in the test above). Measured:
        // 2.1e-2, 2.3e-2 and 1.9e-3 rad.
        for (name, tracked, bound) in [
            ("CT-SMC", sampled_rmse(&chain, ct, &reference), 0.05),
            ("CT-ST-SMC", sampled_rmse(&chain, st, &reference), 0.05),
            ("BS-ST-SMC", sampled_rmse(&chain, bs, &reference), 0.01),
        ] {
            eprintln!("{name} sampled at 1 kHz: RMSE {tracked:e} rad");
            assert!(tracked < bound, "{name} sampled: RMSE {tracked}");
        }
    }

    fn sampled_rmse<G: ChainCascadeGains<3>>(
        chain: &SeaChain<3, SerialArm<3>>,
        law: SeaChainCascade<3, SerialArm<3>, G>,
        reference: &FourierReference<3>,
    ) -> f64
    where
        SeaChainCascade<3, SerialArm<3>, G>:
            ContinuousController<12, 3, 15, Reference = JointTrajectory<3>>,
    {
        let r0 = reference.sample(0.0);
        let x0 = law.consistent_start(
            0.0,
            &chain.state_on(&r0.q, &r0.qd),
            &law.initial_state(),
            &r0,
        );
        let mut controller = sampled(law);
        let spec = JointRunSpec::<3, 12> {
            duration: 4.0,
            dt: 1e-3,
            x0,
            u_limit: SVector::repeat(80.0),
            log_every: 1,
            checks: RunChecks::default(),
        };
        let run = run_joint_tracking(
            chain,
            &mut controller,
            reference,
            chain.links().limits(),
            &spec,
        )
        .unwrap();
        assert_eq!(run.summary.status, RunStatus::Completed);
        let rows = run.log.rows();
        let (mut sum, mut n) = (0.0, 0);
        for row in rows / 2..rows {
            for j in 0..3 {
                sum += (run.q_ref[row * 3 + j] - run.log.x[row * 12 + j]).powi(2);
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn bad_settings_name_the_argument() {
        let chain = three_joint_chain();
        let limit = SVector::<f64, 3>::repeat(80.0);
        let gains = CtSmcGains {
            k: SVector::repeat(2.0),
            lambda: SVector::repeat(20.0),
            phi: 0.05,
            motor: motor_loop(),
        };
        let law = SeaChainCascade::new(gains, chain, &limit).unwrap();
        let e = law.with_realisation(MotorReference::Analytic).unwrap_err();
        assert!(e.to_string().contains("motor_reference"), "{e}");
        let e = law
            .with_discretisation(Discretisation::implicit(1e-3).unwrap())
            .unwrap_err();
        assert!(e.to_string().contains("discretisation"), "{e}");
        let mut bad = gains;
        bad.lambda[1] = -1.0;
        let e = SeaChainCascade::new(bad, chain, &limit).unwrap_err();
        assert!(e.to_string().contains("lambda"), "{e}");
        let e = SeaChainCascade::new(gains, chain, &SVector::from([1.0, 0.0, 1.0])).unwrap_err();
        assert!(e.to_string().contains("tau_max"), "{e}");
        let mut bad = gains;
        bad.motor.kv[0] = f64::NAN;
        let e = SeaChainCascade::new(bad, chain, &limit).unwrap_err();
        assert!(e.to_string().contains("kv_motor"), "{e}");
    }
}
