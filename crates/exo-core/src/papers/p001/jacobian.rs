//! The closed-loop Jacobian of a paper-001 law on the SEA leg (continuous time, or the sampled
//! loop's one-period map), as `exoctl.linearize` reads it: where it is taken (its defaults and
//! its checks, [`JacobianAt`]) and the restriction of a cascade's Jacobian to the internal
//! states that carry dynamics.

use nalgebra::{SVector, Vector2};

use super::laws::Law;
use crate::control::{active_states, CascadeLaw};
use crate::error::{ensure_finite, ensure_positive, ExoError, Result};
use crate::feedback::ContinuousController;
use crate::model::SeaLeg;
use crate::reference::{FourierReference, JointTrajectory, ReferenceSignal};
use crate::sim::ClosedLoop;

/// Where a closed-loop Jacobian is taken; [`JacobianAt::new`] holds the defaults.
#[derive(Debug, Clone)]
pub struct JacobianAt {
    /// The plant.
    pub plant: SeaLeg,
    /// The time, s (0).
    pub t: f64,
    /// The gait.
    pub reference: FourierReference<2>,
    /// The plant state (`None`: on the reference at `t`, springs deflected against gravity, a
    /// cascade's motors on its virtual reference).
    pub x: Option<SVector<f64, 8>>,
    /// The sampled loop's plant step, s (1e-5; RK4).
    pub dt: f64,
    /// The law's internal states (empty: their start values; for a cascade, all of them or
    /// only those that carry dynamics).
    pub xc: Vec<f64>,
    /// The actuator limit (`None`: the plant's `tau_rated`).
    pub u_limit: Option<Vector2<f64>>,
    /// `Some(period)`: the sampled loop's one-period map (`None`: the continuous-time loop).
    pub control_period: Option<f64>,
}

impl JacobianAt {
    /// At `t = 0`, every default.
    pub fn new(plant: SeaLeg, reference: FourierReference<2>) -> Self {
        Self {
            plant,
            t: 0.0,
            reference,
            x: None,
            dt: 1e-5,
            xc: Vec::new(),
            u_limit: None,
            control_period: None,
        }
    }
}

/// The resolved point: `(plant, reference, t, x, xc, limit, sampling)`.
type Point<'a> = (
    &'a SeaLeg,
    &'a FourierReference<2>,
    f64,
    SVector<f64, 8>,
    &'a [f64],
    Vector2<f64>,
    Option<(f64, f64)>,
);

/// The Jacobian of `law`'s closed loop at `at` (plant states, then the law's internal states),
/// row-major, with its width.
pub fn closed_loop_jacobian(law: &Law, at: &JacobianAt) -> Result<(Vec<f64>, usize)> {
    let sampling = at.control_period.map(|period| (period, at.dt));
    if let Some((period, dt)) = sampling {
        ensure_positive("control_period", period)?;
        ensure_positive("dt", dt)?;
    }
    if !at.t.is_finite() {
        return Err(ExoError::NonFinite { name: "t" });
    }
    let limit = at
        .u_limit
        .unwrap_or_else(|| Vector2::repeat(at.plant.params().tau_rated));
    ensure_finite("u_limit", limit.as_slice())?;
    if limit.iter().any(|v| *v <= 0.0) {
        return Err(ExoError::invalid("u_limit", "must be strictly positive"));
    }
    let x = match at.x {
        Some(x) => x,
        None => {
            let r0 = at.reference.sample(at.t);
            law.consistent_start(at.t, &at.plant.state_on(&r0.q, &r0.qd), &r0)
        }
    };
    let p: Point<'_> = (&at.plant, &at.reference, at.t, x, &at.xc, limit, sampling);
    match law {
        Law::PdGravity(l) => Ok((jacobian_with::<_, 0, 8>(l, p)?, 8)),
        Law::Pid(l) => Ok((jacobian_with::<_, 2, 10>(l, p)?, 10)),
        Law::CtSmc(l) => cascade_jacobian(l, p),
        Law::CtSuperTwisting(l) => cascade_jacobian(l, p),
        Law::Backstepping(l) => cascade_jacobian(l, p),
    }
}

fn jacobian_with<C, const NC: usize, const NA: usize>(law: &C, p: Point<'_>) -> Result<Vec<f64>>
where
    C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>>,
{
    let (plant, reference, t, x, xc, limit, sampling) = p;
    let xc = if xc.is_empty() {
        law.start_states(t, &x, &law.initial_state(), &reference.sample(t))
    } else if xc.len() == NC {
        SVector::<f64, NC>::from_column_slice(xc)
    } else {
        return Err(ExoError::ShapeMismatch {
            name: "xc",
            expected: NC,
            got: xc.len(),
        });
    };
    let z = SVector::<f64, NA>::from_fn(|i, _| if i < 8 { x[i] } else { xc[i - 8] });
    let closed = ClosedLoop::<_, _, _, 8, NC, 2>::new::<NA>(plant, law, reference, limit)?;
    let jac = match sampling {
        None => closed.continuous_jacobian(t, &z),
        Some((period, dt)) => closed.sampled_jacobian(t, &z, period, dt)?,
    };
    // nalgebra is column-major; the result is row-major.
    Ok((0..NA)
        .flat_map(|i| (0..NA).map(move |j| (i, j)))
        .map(|(i, j)| jac[(i, j)])
        .collect())
}

/// A cascade's Jacobian restricted to the plant and the internal states that carry dynamics
/// (its own, if any, and its realisation's; see [`active_states`]).
fn cascade_jacobian<C>(law: &C, p: Point<'_>) -> Result<(Vec<f64>, usize)>
where
    C: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>> + CascadeLaw,
{
    let xc = p.4;
    let (idx, n) = active_states(law.own_states(), &law.realisation());
    let keep: Vec<usize> = (0..8).chain(idx[..n].iter().map(|i| 8 + i)).collect();
    let full_xc: Vec<f64> = if xc.is_empty() || xc.len() == 10 {
        xc.to_vec()
    } else if xc.len() == keep.len() - 8 {
        let mut v = vec![0.0; 10];
        for (k, i) in idx[..n].iter().enumerate() {
            v[*i] = xc[k];
        }
        v
    } else {
        return Err(ExoError::ShapeMismatch {
            name: "xc",
            expected: keep.len() - 8,
            got: xc.len(),
        });
    };
    let full = jacobian_with::<_, 10, 18>(law, (p.0, p.1, p.2, p.3, &full_xc, p.5, p.6))?;
    let mut rows = Vec::with_capacity(keep.len() * keep.len());
    for i in &keep {
        for j in &keep {
            rows.push(full[i * 18 + j]);
        }
    }
    Ok((rows, keep.len()))
}
