//! Paper 001's test conditions (`papers::p001::conditions`): presets, rules, the plant they
//! build and the encoders they close the loop through.

use exo_core::error::ExoError;
use exo_core::model::SeaLegParams;
use exo_core::papers::p001::conditions::{Condition, PRESETS};

#[test]
fn presets_carry_section_3s_settings() {
    assert_eq!(PRESETS, ["ideal", "nonideal", "hardware_like"]);
    let ideal = Condition::preset("ideal").unwrap();
    assert_eq!(ideal, Condition::new("ideal"));
    let nonideal = Condition::preset("nonideal").unwrap();
    assert_eq!((nonideal.mass_scale, nonideal.link_damping), (1.2, 0.5));
    assert!(nonideal.control_period.is_none() && nonideal.sensor().is_none());
    let hw = Condition::preset("hardware_like").unwrap();
    assert_eq!(hw.control_period, Some(1.0 / 21.0));
    let s = hw.sensor().unwrap();
    assert_eq!(
        (s.counts_per_rev, s.angle_noise_std, s.seed),
        (4096.0, 1e-4, 42)
    );
    assert!(hw.continuous_inner_loop && !nonideal.continuous_inner_loop);
    for name in PRESETS {
        Condition::preset(name).unwrap().validate().unwrap();
    }
    assert!(Condition::preset("mars").is_err());
}

#[test]
fn each_rule_names_its_field() {
    let bad = [
        (
            Condition {
                mass_scale: 0.0,
                ..Condition::new("x")
            },
            "mass_scale",
        ),
        (
            Condition {
                mass_scale: f64::NAN,
                ..Condition::new("x")
            },
            "mass_scale",
        ),
        (
            Condition {
                link_damping: -0.1,
                ..Condition::new("x")
            },
            "link_damping",
        ),
        (
            Condition {
                angle_noise_std: -1.0,
                ..Condition::new("x")
            },
            "angle_noise_std",
        ),
        (
            Condition {
                control_period: Some(0.0),
                ..Condition::new("x")
            },
            "control_period",
        ),
        (
            Condition {
                counts_per_rev: Some(f64::INFINITY),
                ..Condition::new("x")
            },
            "counts_per_rev",
        ),
    ];
    for (c, field) in bad {
        let e = c.validate().unwrap_err();
        assert!(e.to_string().starts_with(field), "{field}: {e}");
        assert!(!matches!(e, ExoError::Interrupted));
    }
}

#[test]
fn the_plant_scales_masses_and_adds_damping() {
    let base = SeaLegParams::paper_with_human();
    let nonideal = Condition::preset("nonideal").unwrap();
    let p = nonideal.plant(&base);
    assert_eq!(
        (p.m1, p.m2, p.i1, p.i2),
        (base.m1 * 1.2, base.m2 * 1.2, base.i1 * 1.2, base.i2 * 1.2)
    );
    assert_eq!((p.lc1, p.l1, p.k, p.j), (base.lc1, base.l1, base.k, base.j));
    assert_eq!(p.link_damping, base.link_damping.add_scalar(0.5));
    let (h, h0) = (p.human.unwrap(), base.human.unwrap());
    assert_eq!(h.mass_scale, h0.mass_scale * 1.2);
    assert_eq!(h.thigh_mass, h0.thigh_mass);
    assert_eq!(Condition::preset("ideal").unwrap().plant(&base), base);
}
