//! Paper 002's controllers on the 4-joint arm: M1 (PD + G0), M2 (shifted classic PPC), M3
//! (predefined-time PPC) on eq. (44)'s trajectory.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::{PerformanceForm, PrescribedPerformance};
use exo_core::model::serial_arm::join_state;
use exo_core::nn::RbfNetwork;
use exo_core::papers::p002;
use exo_core::prelude::*;
use exo_core::reference::FourierReference;
use exo_core::sim::RunSummary;
use nalgebra::SVector;

mod support;

/// Eq. (44) (the core's default [`p002::DesiredTrajectory`]).
fn eq44() -> FourierReference<4> {
    p002::DesiredTrajectory::default().reference().unwrap()
}

type M3 = PrescribedPerformance<4, 16, 7>;

fn ppc(form: PerformanceForm, scale: f64) -> M3 {
    let nominal = p002::panda4().scaled(scale).unwrap();
    M3::new(
        form,
        p002::ppc_gains(),
        nominal,
        p002::network().unwrap(),
        true,
        85.0,
    )
    .unwrap()
}

fn run<C: Controller<8, 4, Reference = JointTrajectory<4>>>(
    c: &mut C,
    q0: SVector<f64, 4>,
    duration: f64,
) -> (RunSummary, TrajectoryLog) {
    let x0: SVector<f64, 8> = join_state(&q0, &SVector::zeros());
    let (plant, limit) = (p002::panda4(), SVector::repeat(85.0));
    let config = SimConfig::new(duration, 1e-3);
    support::rk4_run(
        &plant,
        c,
        &eq44(),
        &mut IdentitySensor,
        &x0,
        &limit,
        &config,
    )
}

fn rmse_after(log: &TrajectoryLog, t_from: f64) -> [f64; 4] {
    let r = eq44();
    let mut acc = [0.0; 4];
    let mut n = 0;
    for (k, t) in log.t.iter().enumerate() {
        if *t < t_from {
            continue;
        }
        let rq = r.sample(*t).q;
        for i in 0..4 {
            let e = log.x[k * 8 + i] - rq[i];
            acc[i] += e * e;
        }
        n += 1;
    }
    acc.map(|a| (a / n as f64).sqrt())
}

fn paper_q0() -> SVector<f64, 4> {
    SVector::<f64, 4>::from(p002::Q0)
}

/// Largest `|e_i| - bound_i(t)` over the log (negative: always inside).
fn worst_margin(log: &TrajectoryLog, form: &PerformanceForm, e0: &SVector<f64, 4>) -> f64 {
    let r = eq44();
    let mut worst = f64::NEG_INFINITY;
    for (k, t) in log.t.iter().enumerate() {
        let rq = r.sample(*t).q;
        for i in 0..4 {
            let e = log.x[k * 8 + i] - rq[i];
            let (lo, hi) = form.error_bounds(*t, e0[i]);
            worst = worst.max((lo - e).max(e - hi));
        }
    }
    worst
}

#[test]
fn remark_2_holds_with_artanh() {
    let form = p002::m3_form();
    let (lo, hi) = form.error_bounds(0.0, 0.0);
    assert!(lo == f64::NEG_INFINITY && hi == f64::INFINITY);
    let (_, hi) = form.error_bounds(3.0, 0.0);
    assert!((hi - 0.02).abs() < 1e-15, "I(rho_inf) = {hi}");
    // With the printed eta = rho_inf / arctan(rho_inf), I(rho_inf) would not be rho_inf.
    let printed = 0.02 / 0.02f64.atan() * 0.02f64.atanh();
    assert!((printed - 0.02).abs() > 1e-6);
    // Monotonically decreasing bound.
    let mut last = f64::INFINITY;
    for k in 1..400 {
        let (_, b) = form.error_bounds(k as f64 * 0.01, 0.0);
        assert!(b <= last);
        last = b;
    }
}

fn check_transform_derivative(form: PerformanceForm) {
    // theta' = w1 e' + w2, eq. (21), along a decaying e(t), by central differences.
    let c = ppc(form, 1.0);
    let e0 = 0.4;
    let e_of = |t: f64| e0 * (-2.0 * t).exp() + 0.005 * (3.0 * t).sin();
    let ed_of = |t: f64| -2.0 * e0 * (-2.0 * t).exp() + 0.015 * (3.0 * t).cos();
    let mut checked = 0;
    for k in 1..280 {
        let t = k as f64 * 0.01;
        let h = 1e-6;
        let a = c.transform(t, e_of(t), e0);
        if a.at_bound {
            continue;
        }
        let p = c.transform(t + h, e_of(t + h), e0);
        let m = c.transform(t - h, e_of(t - h), e0);
        let fd = (p.theta - m.theta) / (2.0 * h);
        let model = a.w1 * ed_of(t) + a.w2;
        assert!(
            (fd - model).abs() < 1e-5 * (1.0 + fd.abs()),
            "t = {t}: {fd} vs {model}"
        );
        checked += 1;
    }
    assert!(checked > 200);
}

#[test]
fn transformed_error_derivative_matches_eq_21() {
    check_transform_derivative(p002::m3_form());
    check_transform_derivative(p002::m2_form());
}

#[test]
fn m3_keeps_the_error_inside_the_bound_and_rho_inf_after_t() {
    let form = p002::m3_form();
    let mut m3 = ppc(form, 0.8);
    let (s, log) = run(&mut m3, paper_q0(), 10.0);
    assert_eq!(s.status, RunStatus::Completed);
    assert_eq!(m3.status().bound_samples, 0);
    let e0 = paper_q0() - eq44().sample(0.0).q;
    assert!(worst_margin(&log, &form, &e0) < 0.0);
    // After T = 3 s: inside rho_inf = 0.02.
    let r = eq44();
    for (k, t) in log.t.iter().enumerate().filter(|(_, t)| **t >= 3.0) {
        for i in 0..4 {
            assert!((log.x[k * 8 + i] - r.sample(*t).q[i]).abs() < 0.02);
        }
    }
    assert!(log.u.iter().all(|u| u.abs() <= 85.0));
}

#[test]
fn an_unreachable_initial_error_is_reported_not_hidden() {
    // A 3 rad initial error on joint 2 cannot be removed as fast as the bound collapses under
    // 85 N m: the error reaches the bound, the run still gives finite, limited torques, and
    // the status says when and where the bound was first reached.
    let mut m3 = ppc(p002::m3_form(), 0.8);
    let q0 = SVector::<f64, 4>::from([0.0, 3.3, 0.0, 1.57]);
    let (_, log) = run(&mut m3, q0, 5.0);
    assert!(log.u.iter().all(|u| u.is_finite() && u.abs() <= 85.0));
    let st = *m3.status();
    let form = p002::m3_form();
    let e0 = q0 - eq44().sample(0.0).q;
    assert!(
        worst_margin(&log, &form, &e0) >= 0.0,
        "the error reached the bound"
    );
    let (t, _) = st.first_bound.expect("a bound event is reported");
    assert!(st.bound_samples > 0 && t > 0.0 && t < 3.0, "{st:?}");
}

#[test]
fn non_finite_measurements_give_a_finite_command_and_are_counted() {
    let mut m3 = ppc(p002::m3_form(), 0.8);
    let r = eq44().sample(0.0);
    let mut y: SVector<f64, 8> = join_state(&paper_q0(), &SVector::zeros());
    let u = m3.step(0.0, &y, &r);
    assert!(u.iter().all(|v| v.is_finite()));
    y[1] = f64::NAN;
    let u = m3.step(0.001, &y, &r);
    assert!(u.iter().all(|v| v.is_finite() && v.abs() <= 85.0));
    assert!(m3.status().nonfinite_samples >= 1);
    y[1] = 0.3;
    let u = m3.step(0.002, &y, &r);
    assert!(u.iter().all(|v| v.is_finite()));
    assert!(m3.states().w.iter().all(|v| v.is_finite()));
}

#[test]
fn invalid_gains_are_rejected() {
    let nominal = p002::panda4();
    let net = p002::network().unwrap();
    let mut g = p002::ppc_gains();
    g.k1[2] = 0.0;
    let e = M3::new(p002::m3_form(), g, nominal, net, true, 85.0).unwrap_err();
    assert_eq!(e.argument(), "k1");
    let mut g = p002::ppc_gains();
    g.lambda_max = 1.0;
    let e = M3::new(p002::m3_form(), g, nominal, net, true, 85.0).unwrap_err();
    assert_eq!(e.argument(), "lambda_max");
    let bad = PerformanceForm::PredefinedTime {
        t_conv: 3.0,
        phi: 3.0,
        rho_inf: 1.5,
    };
    let e = M3::new(bad, p002::ppc_gains(), nominal, net, true, 85.0).unwrap_err();
    assert_eq!(e.argument(), "rho_inf");
    let wrong = PrescribedPerformance::<4, 12, 7>::new(
        p002::m3_form(),
        p002::ppc_gains(),
        nominal,
        p002::network().unwrap(),
        true,
        85.0,
    );
    assert!(wrong.is_err());
}

#[test]
fn m1_leaves_the_performance_bound() {
    let mut m1 = p002::m1(p002::panda4().scaled(0.8).unwrap());
    let (s, log) = run(&mut m1, paper_q0(), 10.0);
    assert_eq!(s.status, RunStatus::Completed);
    let e0 = paper_q0() - eq44().sample(0.0).q;
    assert!(worst_margin(&log, &p002::m3_form(), &e0) > 0.0);
    // Steady-state joint 4 error above rho_inf: M1 does not reach the prescribed accuracy.
    assert!(rmse_after(&log, 5.0)[3] > 0.02);
}

#[test]
fn rbf_basis_is_eq_8() {
    let net = p002::network::<16, 7>().unwrap();
    let x = SVector::<f64, 16>::from_fn(|i, _| 0.1 * i as f64 - 0.5);
    let s = net.basis(&x);
    for j in 0..7 {
        let c = -3.0 + j as f64;
        assert_eq!(net.centres()[(0, j)], c);
        let d2: f64 = x.iter().map(|v| (v - c) * (v - c)).sum();
        assert!((s[j] - (-d2 / 100.0).exp()).abs() < 1e-15);
        assert!(s[j] > 0.0 && s[j] <= 1.0);
    }
    assert!(RbfNetwork::<16, 7>::diagonal(-3.0, 3.0, 0.0).is_err());
    assert!(RbfNetwork::<16, 7>::diagonal(3.0, -3.0, 1.0).is_err());
}

#[test]
fn the_fallback_policy_keeps_a_failed_run_bounded_and_says_so() {
    use exo_core::control::OnBound;
    // 1.5 rad on joint 3: M3 reaches its bound under 85 N m (see the study's sweep).
    let q0 = SVector::<f64, 4>::from([0.3, 0.3, 1.2, 1.87]);
    let mut plain = ppc(p002::m3_form(), 0.8);
    let (_, log_plain) = run(&mut plain, q0, 8.0);
    assert!(plain.status().first_bound.is_some());
    assert!(plain.status().fallback_since.is_none());
    let mut safe = ppc(p002::m3_form(), 0.8)
        .with_on_bound(OnBound::Fallback {
            kp: SVector::repeat(135.0),
            kd: SVector::repeat(62.0),
        })
        .unwrap();
    let (s, log) = run(&mut safe, q0, 8.0);
    assert_eq!(s.status, RunStatus::Completed);
    let st = *safe.status();
    let (tb, _) = st.first_bound.unwrap();
    assert_eq!(st.fallback_since, Some(tb));
    let r = eq44();
    let final_error = |log: &TrajectoryLog| {
        let k = log.rows() - 1;
        let rq = r.sample(log.t[k]).q;
        (0..4)
            .map(|i| (log.x[k * 8 + i] - rq[i]).abs())
            .fold(0.0, f64::max)
    };
    // The plain law runs away; the fallback brings the arm back near the reference.
    // Regression bounds (commit f11e5ec): "runs away" as more than 1 rad, "back near" as
    // within 0.1 rad (5 rho_inf).
    assert!(final_error(&log_plain) > 1.0, "{}", final_error(&log_plain));
    assert!(final_error(&log) < 0.1, "{}", final_error(&log));
    // Reset clears the latch.
    safe.reset();
    assert_eq!(safe.status().fallback_since, None);
    let bad = ppc(p002::m3_form(), 0.8).with_on_bound(OnBound::Fallback {
        kp: SVector::repeat(-1.0),
        kd: SVector::repeat(1.0),
    });
    assert_eq!(bad.unwrap_err().argument(), "fallback_kp");
}

/// The general tracking run (`sim::run_joint_tracking`, any arm or chain) is paper 002's run on its
/// 4-joint arm: same log, references and outcome, bit for bit, for M1, M2 and M3 with a
/// mismatched nominal model.
#[test]
fn the_general_arm_run_is_the_papers_on_four_joints() {
    use exo_core::model::serial_arm::join_state;
    use exo_core::papers::p002::{run_tracking, PpcSpec, TrackingLaw, TrackingSpec};
    use exo_core::sim::{run_joint_tracking, JointRunSpec, RunChecks};
    let plant = p002::panda4();
    let nominal = plant.scaled(0.8).unwrap();
    let spec = TrackingSpec {
        duration: 4.0,
        ..TrackingSpec::default()
    };
    let general = JointRunSpec::<4, 8> {
        duration: spec.duration,
        dt: spec.dt,
        x0: join_state(&spec.q0, &spec.qd0),
        u_limit: SVector::repeat(spec.u_limit),
        log_every: spec.log_every,
        checks: RunChecks::default(),
    };
    let limits = *plant.limits();
    let reference = eq44();
    let m2 = PpcSpec::of_form("shifted").unwrap();
    for (name, law) in [
        ("M1", TrackingLaw::Pd(p002::m1(nominal))),
        ("M2", TrackingLaw::Ppc(m2.build(nominal).unwrap())),
        (
            "M3",
            TrackingLaw::Ppc(PpcSpec::default().build(nominal).unwrap()),
        ),
    ] {
        let paper = run_tracking(&plant, &mut law.clone(), &spec).unwrap();
        let ours = match law {
            TrackingLaw::Pd(mut c) => {
                run_joint_tracking(&plant, &mut c, &reference, &limits, &general)
            }
            TrackingLaw::Ppc(mut c) => {
                run_joint_tracking(&plant, &mut c, &reference, &limits, &general)
            }
        }
        .unwrap();
        assert_eq!(ours.log, paper.log, "{name}");
        assert_eq!(ours.q_ref, paper.q_ref, "{name}");
        assert_eq!(ours.qd_ref, paper.qd_ref, "{name}");
        assert_eq!(ours.summary, paper.summary, "{name}");
    }
}

/// M3 on arms of 1, 3 and 7 joints (the 7-joint Panda of Gaz et al.) through the general run:
/// every joint's error inside the prescribed bound `rho_inf` after `T`, no bound event.
#[test]
fn m3_keeps_every_joint_inside_its_bound_on_any_arm() {
    use exo_core::control::PpcNodes;
    use exo_core::model::serial_arm::join_state;
    use exo_core::model::SerialArm;
    use exo_core::sim::{run_joint_tracking, JointRunSpec, RunChecks, RunStatus};
    fn check<const N: usize, const NX: usize, const L: usize>(arm: SerialArm<N>, offset: f64)
    where
        SerialArm<N>: exo_core::model::Plant<NX, N>,
        PpcNodes<N, L>: Controller<NX, N, Reference = JointTrajectory<N>>,
    {
        let cos = vec![SVector::<f64, N>::repeat(0.2)];
        let sin = vec![SVector::<f64, N>::repeat(0.1)];
        let reference = FourierReference::new(4.0, SVector::repeat(offset), cos, sin).unwrap();
        let mut law: PpcNodes<N, L> = p002::ppc_settings::<N>("predefined")
            .unwrap()
            .build(arm)
            .unwrap();
        let spec = JointRunSpec::<N, NX> {
            duration: 5.0,
            dt: 1e-3,
            x0: join_state(&reference.sample(0.0).q, &SVector::zeros()),
            u_limit: SVector::repeat(85.0),
            log_every: 1,
            checks: RunChecks::default(),
        };
        let run = run_joint_tracking(&arm, &mut law, &reference, arm.limits(), &spec).unwrap();
        assert_eq!(run.summary.status, RunStatus::Completed, "{N}");
        assert_eq!(law.status().bound_samples, 0, "{N}");
        let worst = (0..run.log.rows())
            .filter(|&i| run.log.t[i] >= 3.0)
            .flat_map(|i| (0..N).map(move |j| (i, j)))
            .map(|(i, j)| (run.log.x[i * NX + j] - run.q_ref[i * N + j]).abs())
            .fold(0.0, f64::max);
        // rho_inf = 0.02 (the paper's) is the guarantee after T = 3 s
        assert!(worst < 0.02, "{N}: {worst}");
    }
    check::<4, 8, 16>(p002::panda4(), 0.3);
    check::<7, 14, 28>(SerialArm::panda7(), 0.3);
    let params = exo_core::model::SerialArmParams::panda7();
    let links: [exo_core::model::Link; 3] = core::array::from_fn(|i| params.links[i]);
    let three = exo_core::model::SerialArmParams {
        links,
        gravity: params.gravity,
        tool: nalgebra::Vector3::zeros(),
        tool_rotation: nalgebra::Matrix3::identity(),
        viscous: SVector::zeros(),
    };
    check::<3, 6, 12>(SerialArm::new(three).unwrap(), 0.3);
    let one: [exo_core::model::Link; 1] = [params.links[1]];
    let one = exo_core::model::SerialArmParams {
        links: one,
        gravity: params.gravity,
        tool: nalgebra::Vector3::zeros(),
        tool_rotation: nalgebra::Matrix3::identity(),
        viscous: SVector::zeros(),
    };
    check::<1, 2, 4>(SerialArm::new(one).unwrap(), 0.3);
}
