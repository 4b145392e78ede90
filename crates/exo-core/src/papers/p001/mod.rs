//! Paper 001: a 2-DOF leg with series elastic actuators and five tracking laws.
//!
//! - [`laws`]: the five-law registry ([`LawKind`], [`Law`]), used by simulation, tuning and
//!   the bindings alike.
//! - [`objective`]: the tuning objective, eq. (52), and the problem each particle solves.
//! - [`jacobian`]: the closed-loop Jacobian about a point (what `exoctl.linearize` reads).
//! - [`plant`]: the plausibility rule of a leg's parameters (`SeaLeg(unchecked=False)`).
//! - [`run`]: one run's spec (defaults and run-mode rules, `validate()`) and its execution.
//! - [`two_rate`]: the hardware-like two-rate loop of a cascaded law (outer stage sampled at
//!   the myRIO's 21 Hz, motor loop in continuous time).

pub mod conditions;
pub mod jacobian;
pub mod laws;
pub mod objective;
pub mod plant;
pub mod run;
pub mod two_rate;

pub use jacobian::{closed_loop_jacobian, JacobianAt};
pub use laws::{
    feedforward_from_name, one_boundary_layer, realisation_label, realisation_settings, BuildLaw,
    Law, LawKind, LawSettings, LegRecorder,
};
pub use objective::{
    window_cost, CostWeights, GainObjective, GainProblem, Normalization, OnlineCost, TunableLaw,
    DIVERGED_COST,
};
pub use plant::check_plausible;
pub use run::{
    inner_loop_from_name, inner_loop_name, split_states, EncoderSettings, Integration, PreparedRun,
    RunSpec,
};
pub use two_rate::simulate_multirate;

#[cfg(test)]
mod tests {
    //! The specs' defaults and rules that the bindings rely on (the bindings only convert).
    use super::*;
    use crate::control::{CtSmc, CtSmcGains, PdGravity};
    use crate::model::{SeaLeg, SeaLegParams};
    use crate::reference::GaitReference;
    use nalgebra::Vector2;

    fn spec(law: Law) -> RunSpec {
        let reference = GaitReference::paper().build().unwrap();
        RunSpec::new(SeaLeg::paper(), law, reference, 0.01, 1e-3)
    }

    #[test]
    fn a_run_picks_its_integrator_by_name_or_by_mode() {
        let mut s = spec(Law::CtSmc(CtSmc::paper()));
        assert_eq!(s.integration().unwrap(), Integration::Rk4);
        s.continuous = true;
        s.jacobian_every = 3;
        let ros2 = Integration::Ros2 { refresh_every: 3 };
        assert_eq!(s.integration().unwrap(), ros2);
        s.integrator = Some("rk4".into());
        assert_eq!(s.integration().unwrap(), Integration::Rk4);
        s.integrator = Some("euler".into());
        assert_eq!(s.integration().unwrap_err().argument(), "integrator");
        s.jacobian_every = 0;
        assert_eq!(s.validate().unwrap_err().argument(), "jacobian_every");
        assert_eq!(
            inner_loop_from_name("fast").unwrap_err().argument(),
            "inner_loop"
        );
        assert!(inner_loop_from_name(inner_loop_name(true)).unwrap());
    }

    #[test]
    fn a_sensor_needs_its_counts() {
        let mut s = spec(Law::PdGravity(PdGravity::paper()));
        s.sensor = Some(EncoderSettings::default());
        let err = s.prepare().err().unwrap();
        assert_eq!(err.argument(), "counts_per_rev");
    }

    #[test]
    fn law_settings_default_to_the_paper_law() {
        let built = CtSmc::build(&LawSettings::new(CtSmcGains::paper())).unwrap();
        assert_eq!(built, CtSmc::paper());
        let mut s = LawSettings::new(CtSmcGains::paper());
        s.motor_reference = Some("spline".into());
        assert_eq!(CtSmc::build(&s).unwrap_err().argument(), "motor_reference");
        assert_eq!(
            one_boundary_layer(Vector2::new(0.1, 0.2))
                .unwrap_err()
                .argument(),
            "phi"
        );
        assert_eq!(
            feedforward_from_name("half").unwrap_err().argument(),
            "feedforward"
        );
    }

    #[test]
    fn the_gain_problem_and_its_rows() {
        let reference = GaitReference::paper().build().unwrap();
        let p = GainProblem::new(SeaLeg::paper(), SeaLeg::paper(), reference);
        p.validate().unwrap();
        assert_eq!(p.settle, p.reference.period());
        assert_eq!(
            CostWeights::from_slice(&[1.0, 1.0, 1.0, 1e4]).unwrap(),
            CostWeights::paper()
        );
        assert_eq!(
            CostWeights::from_slice(&[1.0]).unwrap_err().argument(),
            "weights"
        );
        let rows = [1e-12, 1.0, 1e-10, 1e2, 1e0, 1e12];
        assert_eq!(
            Normalization::from_rows(&rows).unwrap(),
            Normalization::paper()
        );
        let bad = GainProblem { log_every: 0, ..p };
        assert_eq!(bad.validate().unwrap_err().argument(), "log_every");
    }

    #[test]
    fn the_jacobian_point_and_the_plausible_leg() {
        let reference = GaitReference::paper().build().unwrap();
        let mut at = JacobianAt::new(SeaLeg::paper(), reference);
        let law = Law::PdGravity(PdGravity::paper());
        assert_eq!(closed_loop_jacobian(&law, &at).unwrap().1, 8);
        at.xc = vec![0.0; 3];
        assert_eq!(
            closed_loop_jacobian(&law, &at).unwrap_err().argument(),
            "xc"
        );
        assert!(check_plausible(&SeaLegParams::paper()).is_ok());
        let heavy = SeaLegParams {
            m1: 1e9,
            ..SeaLegParams::paper()
        };
        assert_eq!(check_plausible(&heavy).unwrap_err().0, "m1");
        assert!(plant::describe(&SeaLegParams::paper()).starts_with("SeaLeg(m1="));
    }
}
