//! The n-joint arm (paper 002): each quantity checked against an independent one (symmetry and
//! definiteness of M, the power balance qd^T (M' - 2 C) qd = 0, G = dU/dq, energy conservation
//! of the free arm, the Jacobian against finite differences of the forward kinematics).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::model::serial_arm::{join_state, merge_point_mass, DhConvention, DhLink, Link};
use exo_core::model::{Plant, SerialArm, SerialArmParams, UrdfChain};
use exo_core::papers::p002;
use exo_core::sim::{HeldInput, Integrator, Rk4};
use nalgebra::{SMatrix, SVector, Vector3};

mod support;

/// A small deterministic generator (splitmix64) for random states.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector<const N: usize>(&mut self, scale: f64) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|_, _| self.uniform(-scale, scale))
    }
}

/// `count` draws from the generator seeded `seed`, each `K` vectors of the given `scales`
/// (drawn in order: the same numbers as drawing them one by one).
fn draws<const N: usize, const K: usize>(
    seed: u64,
    count: usize,
    scales: [f64; K],
) -> impl Iterator<Item = [SVector<f64, N>; K]> {
    let mut rng = Rng(seed);
    (0..count).map(move |_| scales.map(|s| rng.vector::<N>(s)))
}

/// A test that runs `check` on paper 002's 4-joint arm and on the 7-joint Panda.
macro_rules! on_both_arms {
    ($test:ident, $check:ident) => {
        #[test]
        fn $test() {
            $check(&p002::panda4());
            $check(&SerialArm::panda7());
        }
    };
}

fn check_mass_matrix<const N: usize>(arm: &SerialArm<N>) {
    for [q] in draws::<N, 1>(7, 50, [3.0]) {
        let m = arm.mass_matrix(&q);
        // Symmetric before the final symmetrisation too: compare two RNEA columns directly.
        let zero = SVector::<f64, N>::zeros();
        for i in 0..N {
            for j in 0..N {
                let mut ei = zero;
                ei[i] = 1.0;
                let mut ej = zero;
                ej[j] = 1.0;
                let mij = arm.rnea(&q, &zero, &ej, 0.0)[i];
                let mji = arm.rnea(&q, &zero, &ei, 0.0)[j];
                assert!((mij - mji).abs() < 1e-12, "M not symmetric at ({i}, {j})");
            }
        }
        let eig = nalgebra::DMatrix::from_column_slice(N, N, m.as_slice())
            .symmetric_eigen()
            .eigenvalues;
        assert!(eig.min() > 1e-4, "M not positive definite: {eig}");
    }
}

on_both_arms!(
    mass_matrix_is_symmetric_positive_definite,
    check_mass_matrix
);

fn check_power_balance<const N: usize>(arm: &SerialArm<N>) {
    // qd^T (dM/dt - 2 C) qd = 0 for any C built from the Christoffel symbols; with C qd from
    // RNEA this reads qd^T M' qd = 2 qd^T (C qd).
    for [q, qd] in draws::<N, 2>(11, 50, [3.0, 2.0]) {
        let h = 1e-6;
        let mdot = (arm.mass_matrix(&(q + qd * h)) - arm.mass_matrix(&(q - qd * h))) / (2.0 * h);
        let lhs = qd.dot(&(mdot * qd));
        let rhs = 2.0 * qd.dot(&arm.coriolis(&q, &qd));
        assert!(
            (lhs - rhs).abs() < 1e-6 * (1.0 + lhs.abs()),
            "power balance: {lhs} vs {rhs}"
        );
    }
}

on_both_arms!(coriolis_satisfies_the_power_balance, check_power_balance);

fn check_gravity_gradient<const N: usize>(arm: &SerialArm<N>) {
    for [q] in draws::<N, 1>(13, 50, [3.0]) {
        let g = arm.gravity(&q);
        for i in 0..N {
            let du = support::partial(&q, i, 1e-6, |q| arm.potential_energy(q));
            assert!(
                (du - g[i]).abs() < 1e-7,
                "G[{i}] = {} vs dU/dq = {du}",
                g[i]
            );
        }
        // Joint 1 turns about the vertical: gravity never loads it.
        assert!(g[0].abs() < 1e-12);
    }
}

on_both_arms!(
    gravity_is_the_gradient_of_the_potential_energy,
    check_gravity_gradient
);

#[test]
fn the_free_arm_conserves_energy() {
    let arm = p002::panda4();
    let q = SVector::<f64, 4>::new(0.2, 0.3, -0.4, 1.57);
    let qd = SVector::<f64, 4>::new(1.0, -0.5, 0.8, 0.3);
    let mut x: SVector<f64, 8> = join_state(&q, &qd);
    let e0 = arm.energy(&q, &qd);
    let mut rk4 = Rk4;
    let zero = SVector::<f64, 4>::zeros();
    let dt = 1e-4;
    for k in 0..10_000 {
        x = rk4.step(
            &HeldInput {
                plant: &arm,
                u: zero,
            },
            k as f64 * dt,
            &x,
            dt,
        );
    }
    let (q1, qd1) = (
        x.fixed_rows::<4>(0).into_owned(),
        x.fixed_rows::<4>(4).into_owned(),
    );
    let e1 = arm.energy(&q1, &qd1);
    assert!(qd1.norm() > 0.1, "the arm moved");
    assert!(
        (e1 - e0).abs() < 1e-8 * e0.abs().max(1.0),
        "energy {e0} -> {e1}"
    );
}

#[test]
fn forward_dynamics_inverts_rnea() {
    let arm = SerialArm::panda7();
    for [q, qd, qdd] in draws::<7, 3>(17, 20, [3.0, 2.0, 5.0]) {
        let tau = arm.rnea(&q, &qd, &qdd, 1.0);
        let back = arm.forward_dynamics(&q, &qd, &tau).unwrap();
        assert!((back - qdd).norm() < 1e-9, "{back} vs {qdd}");
        let x: SVector<f64, 14> = join_state(&q, &qd);
        let f = arm.derivative(0.0, &x, &tau);
        assert!((f.fixed_rows::<7>(7) - qdd).norm() < 1e-9);
        assert_eq!(f.fixed_rows::<7>(0), qd.fixed_rows::<7>(0));
    }
}

fn check_jacobian<const N: usize>(arm: &SerialArm<N>) {
    for [q] in draws::<N, 1>(19, 20, [3.0]) {
        let jac = arm.jacobian(&q);
        let (_, r) = arm.forward_kinematics(&q);
        for i in 0..N {
            let dp = support::partial(&q, i, 1e-6, |q| arm.forward_kinematics(q).0);
            for k in 0..3 {
                assert!((dp[k] - jac[(k, i)]).abs() < 1e-8);
            }
            // Angular part: skew(omega) = dR/dq R^T.
            let w = support::partial(&q, i, 1e-6, |q| arm.forward_kinematics(q).1) * r.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            for k in 0..3 {
                assert!((omega[k] - jac[(3 + k, i)]).abs() < 1e-8);
            }
        }
    }
}

on_both_arms!(
    jacobian_matches_finite_differences_of_the_kinematics,
    check_jacobian
);

#[test]
fn panda4_at_zero_has_the_documented_geometry() {
    // At q = 0 the Panda stands straight up: joint 2 at z = 0.333, the elbow (frame 4) at
    // x = 0.0825, z = 0.649, the wrist centre at x = 0, z = 0.649 + 0.384.
    let (p, _) = p002::panda4().forward_kinematics(&SVector::zeros());
    assert!(
        (p - Vector3::new(0.0, 0.0, 0.333 + 0.316 + 0.384)).norm() < 1e-12,
        "{p}"
    );
    let (p7, _) = SerialArm::panda7().forward_kinematics(&SVector::zeros());
    // Flange: x = 0.088, z = 1.033 - 0.107 (the last link points down).
    assert!(
        (p7 - Vector3::new(0.088, 0.0, 1.033 - 0.107)).norm() < 1e-12,
        "{p7}"
    );
}

#[test]
fn the_lumped_wrist_preserves_mass_and_first_moment() {
    let full = SerialArmParams::panda7();
    let four = p002::panda4_params();
    let distal: f64 = full.links[4..].iter().map(|l| l.mass).sum();
    let l4 = &four.links[3];
    assert!((l4.mass - full.links[3].mass - distal).abs() < 1e-12);
    let first = full.links[3].com * full.links[3].mass + four.tool * distal;
    assert!((l4.com * l4.mass - first).norm() < 1e-12);
    // Merging nothing changes nothing.
    let same = merge_point_mass(&full.links[0], 0.0, &Vector3::zeros());
    assert_eq!(same, full.links[0]);
}

#[test]
fn invalid_parameters_are_rejected() {
    let mut p = p002::panda4_params();
    p.links[1].mass = -1.0;
    assert_eq!(SerialArm::new(p).unwrap_err().argument(), "link.mass");
    let mut p = p002::panda4_params();
    p.links[2].inertia[(0, 1)] = 1.0;
    assert_eq!(SerialArm::new(p).unwrap_err().argument(), "link.inertia");
    let mut p = p002::panda4_params();
    p.links[2].inertia[(0, 0)] = 10.0;
    assert_eq!(SerialArm::new(p).unwrap_err().argument(), "link.inertia");
    let mut p = p002::panda4_params();
    p.gravity[2] = f64::NAN;
    assert_eq!(SerialArm::new(p).unwrap_err().argument(), "gravity");
    assert!(p002::panda4().scaled(0.0).is_err());
    let nominal = p002::panda4().scaled(0.8).unwrap();
    assert!((nominal.params().links[0].mass - 0.8 * 4.970684).abs() < 1e-12);
}

#[test]
fn human_torque_is_the_virtual_work_of_the_force() {
    // F . v = tau_h . qd for every qd, v = J_v qd the task point's velocity (eq. (1), (6)).
    let arm = p002::panda4();
    let mut rng = Rng(23);
    for _ in 0..20 {
        let q = rng.vector::<4>(3.0);
        let qd = rng.vector::<4>(2.0);
        let f = Vector3::new(rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0), 5.0);
        let h = 1e-6;
        let v = (arm.forward_kinematics(&(q + qd * h)).0 - arm.forward_kinematics(&(q - qd * h)).0)
            / (2.0 * h);
        let tau_h = arm.human_torque(&q, &f);
        assert!((f.dot(&v) - tau_h.dot(&qd)).abs() < 1e-6);
        let a = arm
            .forward_dynamics_with_human(&q, &qd, &SVector::zeros(), &tau_h)
            .unwrap();
        let b = arm.forward_dynamics(&q, &qd, &tau_h).unwrap();
        assert_eq!(a, b);
    }
}

/// `M(q)` column by column from the RNEA, `M e_j = RNEA(q, 0, e_j, 0)`: what `mass_matrix`
/// computed before the CRBA, kept here as its oracle.
fn rnea_mass_matrix<const N: usize>(arm: &SerialArm<N>, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
    let zero = SVector::<f64, N>::zeros();
    SMatrix::<f64, N, N>::from_fn(|i, j| {
        let mut e = zero;
        e[j] = 1.0;
        arm.rnea(q, &zero, &e, 0.0)[i]
    })
}

/// The CRBA's `M` (Featherstone Table 6.2) against N RNEA passes, to 1e-12 relative (the
/// largest entry's difference over the largest entry), exactly symmetric; the composite-body
/// gravity against the RNEA's; and the Cholesky forward dynamics against the RNEA it inverts.
fn check_crba<const N: usize>(what: &str, arm: &SerialArm<N>) {
    for [q, qd, qdd] in draws::<N, 3>(23, 100, [3.2, 2.0, 5.0]) {
        let m = arm.mass_matrix(&q);
        let oracle = rnea_mass_matrix(arm, &q);
        let err = (m - oracle).abs().max() / oracle.abs().max();
        assert!(
            err < 1e-12,
            "{what}: CRBA vs RNEA columns, relative {err:e}"
        );
        assert_eq!(m, m.transpose(), "{what}: M not exactly symmetric");
        let zero = SVector::<f64, N>::zeros();
        let (g, g_rnea) = (arm.gravity(&q), arm.rnea(&q, &zero, &zero, 1.0));
        let err = (g - g_rnea).abs().max() / g_rnea.abs().max();
        assert!(
            err < 1e-12,
            "{what}: composite G vs RNEA G, relative {err:e}"
        );
        // The shared-transform pair is the two calls' numbers, bit for bit.
        assert_eq!(
            arm.mass_matrix_and_bias(&q, &qd),
            (m, arm.bias(&q, &qd)),
            "{what}: mass_matrix_and_bias"
        );
        let tau = arm.rnea(&q, &qd, &qdd, 1.0);
        let back = arm.forward_dynamics(&q, &qd, &tau).unwrap();
        let scale = 1.0 + qdd.abs().max();
        assert!(
            (back - qdd).abs().max() < 1e-10 * scale,
            "{what}: forward dynamics {back} vs {qdd}"
        );
    }
}

fn urdf_arm<const N: usize>(file: &str, base: &str, tip: &str) -> SerialArm<N> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/urdf");
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    UrdfChain::parse(&text, base, tip)
        .unwrap()
        .arm::<N>()
        .unwrap()
}

/// A 5-joint standard-DH arm with off-axis centres of mass and full inertia tensors (its
/// joints become placed frames, [`SerialArmParams::from_dh`]).
fn standard_dh_arm() -> SerialArm<5> {
    let links: [DhLink; 5] = std::array::from_fn(|i| {
        let k = i as f64;
        DhLink {
            a: 0.1 + 0.05 * k,
            alpha: [0.5, -0.5, 0.0, 0.5, -0.5][i] * std::f64::consts::PI,
            d: 0.2 - 0.03 * k,
            offset: 0.1 * k - 0.2,
            mass: 2.0 - 0.3 * k,
            com: Vector3::new(-0.05 + 0.01 * k, 0.02, 0.03 - 0.01 * k),
            inertia: Link::inertia_from([0.02, 0.001, -0.002, 0.03, 0.002, 0.025]),
        }
    });
    let gravity = Vector3::new(0.3, -0.2, -9.81);
    let params = SerialArmParams::from_dh(
        &links,
        DhConvention::Standard,
        gravity,
        Vector3::new(0.0, 0.0, 0.1),
    );
    SerialArm::new(params).unwrap()
}

#[test]
fn the_composite_rigid_body_mass_matrix_equals_the_rnea_columns() {
    check_crba(
        "Panda URDF",
        &urdf_arm::<7>("panda.urdf", "panda_link0", "panda_link8"),
    );
    check_crba(
        "double pendulum URDF",
        &urdf_arm::<2>("double_pendulum.urdf", "base_link", "link2"),
    );
    check_crba("standard-DH arm", &standard_dh_arm());
    check_crba("Panda modified DH", &SerialArm::panda7());
    check_crba("paper 002's arm", &p002::panda4());
}
