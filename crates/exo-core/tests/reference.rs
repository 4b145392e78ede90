//! References: analytic derivatives, the Winter fit, the angle conventions.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::reference::winter::{HIP_FLEXION_DEG, KNEE_FLEXION_DEG};
use exo_core::reference::{AngleConvention, FourierReference, GaitReference, ReferenceSignal};
use nalgebra::Vector2;

#[test]
fn derivatives_match_finite_differences_of_the_next_lower_one() {
    let r = GaitReference::paper().build().unwrap();
    let h = 1e-5;
    for i in 0..200 {
        let t = -3.0 + i as f64 * 0.173;
        let s = r.sample(t);
        let p = r.sample(t + h);
        let m = r.sample(t - h);
        let pairs = [
            (s.qd, (p.q - m.q) / (2.0 * h)),
            (s.qdd, (p.qd - m.qd) / (2.0 * h)),
            (s.qddd, (p.qdd - m.qdd) / (2.0 * h)),
            (s.qdddd, (p.qddd - m.qddd) / (2.0 * h)),
        ];
        for (analytic, numeric) in pairs {
            let scale = analytic.abs().max().max(1.0);
            assert!(
                (analytic - numeric).abs().max() < 1e-6 * scale,
                "t = {t}: {analytic:?} vs {numeric:?}"
            );
        }
    }
}

#[test]
fn recurrence_matches_direct_evaluation_far_from_the_origin() {
    let cos = vec![
        Vector2::new(0.3, -0.1),
        Vector2::new(0.05, 0.2),
        Vector2::new(-0.02, 0.01),
    ];
    let sin = vec![
        Vector2::new(-0.2, 0.4),
        Vector2::new(0.1, 0.0),
        Vector2::new(0.03, -0.07),
    ];
    let r = FourierReference::new(1.7, Vector2::new(0.1, -0.5), cos.clone(), sin.clone()).unwrap();
    for t in [0.0, 0.4, 123.456, 1e5 + 0.3] {
        let w = std::f64::consts::TAU / 1.7;
        let mut direct = Vector2::new(0.1, -0.5);
        for k in 0..3 {
            let (s, c) = (w * (k + 1) as f64 * t).sin_cos();
            direct += cos[k] * c + sin[k] * s;
        }
        assert!((r.sample(t).q - direct).abs().max() < 1e-9, "t = {t}");
    }
}

#[test]
fn reference_is_periodic() {
    let r = GaitReference::paper().build().unwrap();
    for t in [0.0, 1.0, 3.3] {
        assert!((r.sample(t).q - r.sample(t + 6.2).q).abs().max() < 1e-12);
    }
}

#[test]
fn winter_fit_is_within_a_degree_rms_in_clinical_angles() {
    let spec = GaitReference {
        convention: AngleConvention::Clinical,
        ..GaitReference::paper()
    };
    let r = spec.build().unwrap();
    let n = HIP_FLEXION_DEG.len();
    let mut sq = Vector2::zeros();
    for i in 0..n {
        let q = r.sample(6.2 * i as f64 / n as f64).q;
        let e = Vector2::new(
            q[0].to_degrees() - HIP_FLEXION_DEG[i],
            q[1].to_degrees() - KNEE_FLEXION_DEG[i],
        );
        sq += e.component_mul(&e);
    }
    let rms = (sq / n as f64).map(f64::sqrt);
    // REFERENCES.md: a 4-6 harmonic series fits Winter's data within 0.1-0.8 deg RMS.
    assert!(rms.max() < 0.8, "RMS fit error {rms:?} deg");
}

#[test]
fn horizontal_convention_hangs_the_thigh_and_flips_the_knee() {
    let clinical = GaitReference {
        convention: AngleConvention::Clinical,
        ..GaitReference::paper()
    }
    .build()
    .unwrap();
    let horizontal = GaitReference::paper().build().unwrap();
    for t in [0.0, 2.0, 4.0] {
        let c = clinical.sample(t);
        let h = horizontal.sample(t);
        assert!((h.q[0] - (c.q[0] - std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
        assert!((h.q[1] + c.q[1]).abs() < 1e-12);
        assert!((h.qd[1] + c.qd[1]).abs() < 1e-12);
    }
}

#[test]
fn bad_references_are_rejected() {
    assert_eq!(
        FourierReference::<2>::new(0.0, Vector2::zeros(), vec![], vec![])
            .unwrap_err()
            .argument(),
        "period"
    );
    assert_eq!(
        FourierReference::<2>::new(1.0, Vector2::new(f64::NAN, 0.0), vec![], vec![])
            .unwrap_err()
            .argument(),
        "offset"
    );
    assert_eq!(
        FourierReference::<2>::new(1.0, Vector2::zeros(), vec![Vector2::zeros()], vec![])
            .unwrap_err()
            .argument(),
        "sin"
    );
    let too_many = GaitReference {
        harmonics: 25,
        ..GaitReference::paper()
    };
    assert_eq!(too_many.build().unwrap_err().argument(), "harmonics");
}
