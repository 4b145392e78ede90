//! Paper 000's plant as its callers address it: the named parameters of the sit-to-stand
//! exoskeleton (one table, [`PLANT_PARAMS`], for setting and for reading them: the bindings'
//! keyword overrides and `params()` dict) and its states and torques over many samples at once.

use nalgebra::{SVector, Vector2};

use crate::error::{ExoError, Result};
use crate::model::{MuscleParams, SitToStandExo};

/// One named parameter of the plant: its name, whether one value stands for every slot, and
/// its slots (1, 2 or 4 numbers in the plant).
#[derive(Debug, Clone, Copy)]
pub struct PlantParam {
    /// The parameter's name (the keyword the bindings take).
    pub name: &'static str,
    /// Whether a single value is given to every slot (the per-muscle and per-joint values).
    pub broadcast: bool,
    /// Its slots in the plant.
    pub slots: fn(&mut SitToStandExo) -> Vec<&mut f64>,
}

impl PlantParam {
    /// Its values in `plant`.
    pub fn get(&self, plant: &SitToStandExo) -> Vec<f64> {
        let mut p = *plant;
        (self.slots)(&mut p).into_iter().map(|v| *v).collect()
    }

    /// Writes `values` (one per slot) into `plant`; the plant's `validate()` checks them.
    pub fn set(&self, plant: &mut SitToStandExo, values: &[f64]) -> Result<()> {
        let mut slots = (self.slots)(plant);
        if slots.len() != values.len() {
            return Err(ExoError::ShapeMismatch {
                name: self.name,
                expected: slots.len(),
                got: values.len(),
            });
        }
        for (slot, v) in slots.iter_mut().zip(values) {
            **slot = *v;
        }
        Ok(())
    }
}

fn muscles(p: &mut SitToStandExo, f: fn(&mut MuscleParams) -> &mut f64) -> Vec<&mut f64> {
    p.muscles.iter_mut().flatten().map(f).collect()
}

/// A [`PlantParam`] entry: `param!(name, broadcast, |p| slots)`.
macro_rules! param {
    ($name:literal, $broadcast:literal, $slots:expr) => {
        PlantParam {
            name: $name,
            broadcast: $broadcast,
            slots: $slots,
        }
    };
}

/// Every named parameter of the plant, in the order of its `params()`: link masses,
/// inertias, lengths and centres of mass (thigh, trunk), gravity, per joint the motor limit
/// and passive damping, per muscle (knee extensor, knee flexor, hip extensor, hip flexor) the
/// parameters of eq. (2)-(4), and per joint the disturbance of the studies.
pub const PLANT_PARAMS: [PlantParam; 18] = [
    param!("masses", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.mass).collect()
    }),
    param!("inertias", false, |p| {
        p.dynamics
            .links
            .iter_mut()
            .map(|l| &mut l.inertia)
            .collect()
    }),
    param!("lengths", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.length).collect()
    }),
    param!("coms", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.com).collect()
    }),
    param!("gravity", false, |p| vec![&mut p.dynamics.gravity]),
    param!("motor_limit", true, |p| p.motor_limit.iter_mut().collect()),
    param!("passive_damping", true, |p| {
        p.passive.iter_mut().map(|j| &mut j.damping).collect()
    }),
    param!("t_activation", true, |p| muscles(p, |m| &mut m
        .t_activation)),
    param!("t_fatigue", true, |p| muscles(p, |m| &mut m.t_fatigue)),
    param!("t_recovery", true, |p| muscles(p, |m| &mut m.t_recovery)),
    param!("mu_min", true, |p| muscles(p, |m| &mut m.mu_min)),
    param!("peak_torque", true, |p| muscles(p, |m| &mut m.peak_torque)),
    param!("optimal_angle", true, |p| {
        muscles(p, |m| &mut m.optimal_angle)
    }),
    param!("angle_width", true, |p| muscles(p, |m| &mut m.angle_width)),
    param!("max_speed", true, |p| muscles(p, |m| &mut m.max_speed)),
    param!("direction", true, |p| muscles(p, |m| &mut m.direction)),
    param!("disturbance_amplitude", true, |p| {
        p.disturbance_amplitude.iter_mut().collect()
    }),
    param!("disturbance_frequency", true, |p| {
        p.disturbance_frequency.iter_mut().collect()
    }),
];

/// The state at joint angles `theta` and velocities `theta_dot` with every muscle at
/// activation `a` and fatigue `mu`, both in `[0, 1]`.
pub fn state_at(
    plant: &SitToStandExo,
    theta: &Vector2<f64>,
    theta_dot: &Vector2<f64>,
    a: f64,
    mu: f64,
) -> Result<SVector<f64, 12>> {
    for (name, v) in [("activation", a), ("fatigue", mu)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(ExoError::out_of_range(name, "must lie in [0, 1]"));
        }
    }
    Ok(plant.state(theta, theta_dot, a, mu))
}

/// The net FES torque per joint (eq. (2)-(4)) of each state in `x` (row-major rows of 12):
/// two values per row.
pub fn fes_torque_rows(plant: &SitToStandExo, x: &[f64]) -> Vec<f64> {
    x.chunks_exact(12)
        .flat_map(|row| {
            let tau = plant.fes_torque(&SVector::<f64, 12>::from_column_slice(row));
            [tau[0], tau[1]]
        })
        .collect()
}

/// The inverse dynamics `J theta'' + C theta' + G - tau_p` (eq. (1)) of each sample of the
/// motion `(theta, theta', theta'')` (row-major rows of 2, equally many): the actuation that
/// produces it, two values per row.
pub fn inverse_dynamics_rows(
    plant: &SitToStandExo,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> Result<Vec<f64>> {
    if theta_dot.len() != theta.len() || theta_ddot.len() != theta.len() {
        return Err(ExoError::invalid(
            "theta_dot",
            "theta, theta_dot and theta_ddot must have the same shape",
        ));
    }
    let pair = |v: &[f64]| Vector2::new(v[0], v[1]);
    let rows = theta.chunks_exact(2).zip(theta_dot.chunks_exact(2));
    Ok(rows
        .zip(theta_ddot.chunks_exact(2))
        .flat_map(|((q, qd), qdd)| {
            let tau = plant.inverse_dynamics(&pair(q), &pair(qd), &pair(qdd));
            [tau[0], tau[1]]
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_reads_back_what_was_written_and_checks_its_length() {
        let mut plant = SitToStandExo::sit_to_stand();
        for param in &PLANT_PARAMS {
            let values: Vec<f64> = param.get(&plant).iter().map(|v| v + 0.25).collect();
            assert!(matches!(values.len(), 1 | 2 | 4), "{}", param.name);
            param.set(&mut plant, &values).unwrap();
            assert_eq!(param.get(&plant), values, "{}", param.name);
            let short = &values[..values.len() - 1];
            assert!(param.set(&mut plant, short).is_err(), "{}", param.name);
        }
    }

    #[test]
    fn rows_agree_with_the_plant_and_unequal_motions_are_refused() {
        let plant = SitToStandExo::sit_to_stand();
        let x: SVector<f64, 12> =
            plant.state(&Vector2::new(-1.0, 0.5), &Vector2::zeros(), 0.4, 0.9);
        let rows = fes_torque_rows(&plant, &[x.as_slice(), x.as_slice()].concat());
        let one = plant.fes_torque(&x);
        assert_eq!(rows, vec![one[0], one[1], one[0], one[1]]);
        let q = [-1.0, 0.5, -0.8, 0.4];
        let tau = inverse_dynamics_rows(&plant, &q, &q, &q).unwrap();
        let v = Vector2::new(-0.8, 0.4);
        assert_eq!(&tau[2..], plant.inverse_dynamics(&v, &v, &v).as_slice());
        assert!(inverse_dynamics_rows(&plant, &q, &q[..2], &q).is_err());
        assert!(state_at(&plant, &v, &v, 1.5, 1.0).is_err());
    }
}
