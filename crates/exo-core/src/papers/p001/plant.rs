//! How far a leg's parameters may sit from paper 001's presets (Tables 2 and 3) before
//! `exoctl.SeaLeg` asks for `unchecked=True` (the one home of that rule), the presets and the
//! leg's description.

use crate::model::{SeaLeg, SeaLegParams};

/// Table 2's leg, with Table 3's human segments when `human`.
pub fn preset(human: bool) -> SeaLeg {
    let params = if human {
        SeaLegParams::paper_with_human()
    } else {
        SeaLegParams::paper()
    };
    // The presets are valid by construction; validate anyway rather than unwrap.
    SeaLeg::new(params).unwrap_or_else(|_| SeaLeg::paper())
}

/// A leg's short description (its masses, springs and whether it carries the human).
pub fn describe(p: &SeaLegParams) -> String {
    let human = if p.human.is_some() { "True" } else { "None" };
    let (m1, m2, k) = (p.m1, p.m2, p.k);
    format!(
        "SeaLeg(m1={m1}, m2={m2}, k=({}, {}), human={human})",
        k[0], k[1]
    )
}

/// How far (a factor, either way) a positive parameter may sit from Table 2's (or Table 3's)
/// value.
pub const PLAUSIBLE_FACTOR: f64 = 1e4;

/// Refuses parameters far outside a physically plausible range: every positive mass, length,
/// inertia, stiffness and damping within a factor of [`PLAUSIBLE_FACTOR`] of the preset (so
/// eight orders of magnitude in all), gravity within [0, 1e3] m/s^2, the human's segment
/// masses and `mass_scale` likewise. The first implausible parameter, with the reason, is the
/// error (the core's sign and finiteness checks are `SeaLeg::new`'s, not these).
pub fn check_plausible(p: &SeaLegParams) -> core::result::Result<(), (&'static str, String)> {
    let preset = SeaLegParams::paper_with_human();
    let check = |name: &'static str, v: f64, reference: f64| {
        if v > 0.0
            && reference > 0.0
            && !(reference / PLAUSIBLE_FACTOR..=reference * PLAUSIBLE_FACTOR).contains(&v)
        {
            return Err((
                name,
                format!(
                    "{v:e} is more than a factor {PLAUSIBLE_FACTOR:e} from the preset \
                     {reference:e}: physically implausible (pass unchecked=True to accept it)"
                ),
            ));
        }
        Ok(())
    };
    for (name, v, r) in [
        ("m1", p.m1, preset.m1),
        ("m2", p.m2, preset.m2),
        ("lc1", p.lc1, preset.lc1),
        ("lc2", p.lc2, preset.lc2),
        ("l1", p.l1, preset.l1),
        ("l2", p.l2, preset.l2),
        ("i1", p.i1, preset.i1),
        ("i2", p.i2, preset.i2),
        ("tau_rated", p.tau_rated, preset.tau_rated),
    ] {
        check(name, v, r)?;
    }
    for i in 0..2 {
        check("j", p.j[i], preset.j[i])?;
        check("b", p.b[i], preset.b[i])?;
        check("k", p.k[i], preset.k[i])?;
    }
    if !(0.0..=1e3).contains(&p.gravity) {
        return Err((
            "gravity",
            "must lie in [0, 1e3] m/s^2 (pass unchecked=True to accept it)".to_string(),
        ));
    }
    if let (Some(h), Some(r)) = (&p.human, &preset.human) {
        for (name, v, rv) in [
            ("human.thigh_mass", h.thigh_mass, r.thigh_mass),
            ("human.shank_mass", h.shank_mass, r.shank_mass),
            ("human.foot_mass", h.foot_mass, r.foot_mass),
            ("human.mass_scale", h.mass_scale, r.mass_scale),
        ] {
            check(name, v, rv)?;
        }
    }
    Ok(())
}
