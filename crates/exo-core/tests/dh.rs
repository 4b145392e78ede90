//! Arms from DH tables in both conventions, and the general joint form against the DH one.
#![allow(clippy::unwrap_used)]

use exo_core::model::{DhConvention, DhLink, JointFrame, Link, SerialArm, SerialArmParams};
use nalgebra::{Matrix3, Matrix4, SVector, Vector3};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// The Panda's modified-DH arm and the same arm with each joint written as a placement
/// (`Rot_x(alpha)`, origin `(a, -sin(alpha) d, cos(alpha) d)`, axis z) agree to rounding.
#[test]
fn placed_joints_reproduce_the_modified_dh_kernel() {
    let dh = SerialArm::panda7();
    let mut params = *dh.params();
    for link in params.links.iter_mut() {
        let JointFrame::ModifiedDh {
            a,
            alpha,
            d,
            offset,
        } = link.joint
        else {
            panic!("the preset is modified DH");
        };
        let (s, c) = alpha.sin_cos();
        let rot_x = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
        let rot_z = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), offset).into_inner();
        link.joint = JointFrame::Placed {
            rotation: rot_x * rot_z,
            translation: Vector3::new(a, -s * d, c * d),
            axis: Vector3::z(),
        };
    }
    let placed = SerialArm::new(params).unwrap();
    let q = SVector::<f64, 7>::from_fn(|i, _| 0.3 * i as f64 - 0.8);
    let qd = SVector::<f64, 7>::from_fn(|i, _| 0.5 - 0.2 * i as f64);
    let pairs = [
        (
            dh.mass_matrix(&q).as_slice().to_vec(),
            placed.mass_matrix(&q).as_slice().to_vec(),
        ),
        (
            dh.bias(&q, &qd).as_slice().to_vec(),
            placed.bias(&q, &qd).as_slice().to_vec(),
        ),
        (
            dh.jacobian(&q).as_slice().to_vec(),
            placed.jacobian(&q).as_slice().to_vec(),
        ),
        (
            dh.forward_kinematics(&q).0.as_slice().to_vec(),
            placed.forward_kinematics(&q).0.as_slice().to_vec(),
        ),
    ];
    for (a, b) in pairs {
        assert!(
            a.iter().zip(&b).all(|(x, y)| close(*x, *y, 1e-12)),
            "{a:?} vs {b:?}"
        );
    }
}

fn planar(
    convention: DhConvention,
    l: [f64; 2],
    lc: [f64; 2],
    m: [f64; 2],
    izz: [f64; 2],
) -> SerialArm<2> {
    // Standard DH puts frame i at the far end of link i, so the centre of mass sits at
    // x = lc - l there; modified DH puts it at the joint, so at x = lc (and the second joint
    // is a_2 = l_1 away).
    let row = |i: usize| DhLink {
        a: match convention {
            DhConvention::Standard => l[i],
            DhConvention::Modified => {
                if i == 0 {
                    0.0
                } else {
                    l[0]
                }
            }
        },
        alpha: 0.0,
        d: 0.0,
        offset: 0.0,
        mass: m[i],
        com: match convention {
            DhConvention::Standard => Vector3::new(lc[i] - l[i], 0.0, 0.0),
            DhConvention::Modified => Vector3::new(lc[i], 0.0, 0.0),
        },
        inertia: Matrix3::from_diagonal(&Vector3::new(0.03, 0.04, izz[i])),
    };
    let gravity = Vector3::new(0.0, -9.81, 0.0);
    let tool = match convention {
        DhConvention::Standard => Vector3::zeros(),
        DhConvention::Modified => Vector3::new(l[1], 0.0, 0.0),
    };
    SerialArm::new(SerialArmParams::from_dh(
        &[row(0), row(1)],
        convention,
        gravity,
        tool,
    ))
    .unwrap()
}

/// A planar two-link arm in either convention has the textbook M(q) and G(q) and its tip at
/// `(l1 c1 + l2 c12, l1 s1 + l2 s12)`.
#[test]
fn both_conventions_give_the_planar_two_link_arm() {
    let (l, lc, m, izz) = ([0.4, 0.35], [0.18, 0.15], [3.0, 2.0], [0.05, 0.03]);
    let g = 9.81;
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        let arm = planar(convention, l, lc, m, izz);
        for (q1, q2) in [(0.3, -0.7), (1.2, 0.4), (-2.0, 2.5)] {
            let q = SVector::<f64, 2>::new(q1, q2);
            let c2 = q2.cos();
            let m11 = m[0] * lc[0].powi(2)
                + izz[0]
                + m[1] * (l[0].powi(2) + lc[1].powi(2) + 2.0 * l[0] * lc[1] * c2)
                + izz[1];
            let m12 = m[1] * (lc[1].powi(2) + l[0] * lc[1] * c2) + izz[1];
            let m22 = m[1] * lc[1].powi(2) + izz[1];
            let mm = arm.mass_matrix(&q);
            for (got, want) in [
                (mm[(0, 0)], m11),
                (mm[(0, 1)], m12),
                (mm[(1, 0)], m12),
                (mm[(1, 1)], m22),
            ] {
                assert!(close(got, want, 1e-12), "{convention:?} M: {got} vs {want}");
            }
            let g2 = m[1] * lc[1] * g * (q1 + q2).cos();
            let g1 = (m[0] * lc[0] + m[1] * l[0]) * g * q1.cos() + g2;
            let gg = arm.gravity(&q);
            assert!(
                close(gg[0], g1, 1e-12) && close(gg[1], g2, 1e-12),
                "{convention:?} G: {gg:?}"
            );
            let (tip, _) = arm.forward_kinematics(&q);
            let want = [
                l[0] * q1.cos() + l[1] * (q1 + q2).cos(),
                l[0] * q1.sin() + l[1] * (q1 + q2).sin(),
            ];
            assert!(
                close(tip[0], want[0], 1e-12) && close(tip[1], want[1], 1e-12),
                "{tip:?}"
            );
        }
    }
}

/// A spatial standard-DH arm: its tip is the product of the standard DH matrices (the
/// convention's definition) and G is the gradient of the potential energy of the centres of
/// mass placed by those matrices.
#[test]
fn a_spatial_standard_dh_arm_follows_the_definition() {
    let rows = [
        (0.1, 0.5 * std::f64::consts::PI, 0.3, 0.2),
        (0.4, 0.0, 0.05, -0.1),
        (0.05, -0.5 * std::f64::consts::PI, 0.0, 0.0),
    ];
    let coms = [
        Vector3::new(-0.05, 0.01, 0.02),
        Vector3::new(-0.2, 0.0, 0.03),
        Vector3::new(0.0, 0.02, 0.05),
    ];
    let masses = [2.0, 1.5, 0.8];
    let links: [DhLink; 3] = std::array::from_fn(|i| DhLink {
        a: rows[i].0,
        alpha: rows[i].1,
        d: rows[i].2,
        offset: rows[i].3,
        mass: masses[i],
        com: coms[i],
        inertia: Link::inertia_from([0.02, 0.001, 0.0, 0.03, 0.002, 0.025]),
    });
    let tool = Vector3::new(0.0, 0.0, 0.1);
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let arm = SerialArm::new(SerialArmParams::from_dh(
        &links,
        DhConvention::Standard,
        gravity,
        tool,
    ))
    .unwrap();
    let dh = |i: usize, q: f64| -> Matrix4<f64> {
        let (a, alpha, d, off) = rows[i];
        let (st, ct) = (q + off).sin_cos();
        let (sa, ca) = alpha.sin_cos();
        Matrix4::new(
            ct,
            -st * ca,
            st * sa,
            a * ct,
            st,
            ct * ca,
            -ct * sa,
            a * st,
            0.0,
            sa,
            ca,
            d,
            0.0,
            0.0,
            0.0,
            1.0,
        )
    };
    let energy = |q: &SVector<f64, 3>| -> f64 {
        let mut t = Matrix4::identity();
        let mut u = 0.0;
        for i in 0..3 {
            t *= dh(i, q[i]);
            let c = t * coms[i].push(1.0);
            u -= masses[i] * gravity.dot(&c.xyz());
        }
        u
    };
    let q = SVector::<f64, 3>::new(0.4, -1.1, 0.7);
    let t = dh(0, q[0]) * dh(1, q[1]) * dh(2, q[2]);
    let tip = t * tool.push(1.0);
    let (p, r) = arm.forward_kinematics(&q);
    assert!((p - tip.xyz()).norm() < 1e-12, "{p:?} vs {:?}", tip.xyz());
    assert!((r - t.fixed_view::<3, 3>(0, 0)).norm() < 1e-12);
    let h = 1e-6;
    let g = arm.gravity(&q);
    for j in 0..3 {
        let mut up = q;
        up[j] += h;
        let mut down = q;
        down[j] -= h;
        let fd = (energy(&up) - energy(&down)) / (2.0 * h);
        assert!((fd - g[j]).abs() < 1e-7, "G[{j}]: {} vs dU/dq {fd}", g[j]);
    }
    assert!((arm.potential_energy(&q) - energy(&q)).abs() < 1e-12);
}
