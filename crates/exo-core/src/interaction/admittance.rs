//! The outer loop of an admittance-controlled interaction: the task-space admittance model
//! and the closed-loop inverse kinematics (paper 002, eq. (3) and (5), section II.A, III.D).
//!
//! ```text
//! M_x (x_c'' - x_d'') + B_x (x_c' - x_d') + K_x (x_c - x_d) = F_h                    (3)
//! q_c = integral of K_c J^T(q_c) (x_c - psi(q_c)) dt                                (5)
//! ```
//!
//! The admittance runs in the `m = 2` task plane (the paper's X and Y axes), with diagonal
//! `M_x, B_x, K_x`. `B_x` is either constant or force-adapted ([`Damping::ForceAdaptive`],
//! our form of paper 002's ref. \[21\], `docs/assumptions.md` F4).
//! Both states advance by semi-implicit Euler at the control period, as on a device (velocity
//! first, then the position with the new velocity). The CLIK runs on the 3-D position of the
//! task point: the plane's two coordinates from the admittance and the height held at its
//! initial value (F3). Nothing allocates.

use nalgebra::{SVector, Vector2, Vector3};

use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, Result};
use crate::model::SerialArm;

/// The damping `B_x` of (3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// A constant damping per axis, N s/m (C1, C3).
    Constant(Vector2<f64>),
    /// C2, damping adapted to the sensed force (ref. \[21\], our form, F4):
    /// `B_i = b_min + (b_max - b_min) exp(-|F_h,i| / f_ref)` per axis: large damping (precise,
    /// heavy) when the human barely pushes, low damping (light) when they push to move.
    ForceAdaptive {
        /// Damping at large force, N s/m.
        b_min: f64,
        /// Damping at zero force, N s/m.
        b_max: f64,
        /// Force scale of the adaptation, N.
        f_ref: f64,
    },
}

impl Damping {
    fn validate(&self) -> Result<()> {
        match *self {
            Self::Constant(b) => {
                for v in b.iter() {
                    ensure_non_negative("damping", *v)?;
                }
            }
            Self::ForceAdaptive {
                b_min,
                b_max,
                f_ref,
            } => {
                ensure_non_negative("b_min", b_min)?;
                ensure_non_negative("b_max", b_max)?;
                if b_max < b_min {
                    return Err(crate::ExoError::invalid("b_max", "must not be below b_min"));
                }
                ensure_positive("f_ref", f_ref)?;
            }
        }
        Ok(())
    }

    /// The damping per axis for the sensed force `force`.
    #[inline]
    pub fn at(&self, force: &Vector2<f64>) -> Vector2<f64> {
        match *self {
            Self::Constant(b) => b,
            Self::ForceAdaptive {
                b_min,
                b_max,
                f_ref,
            } => force.map(|f| b_min + (b_max - b_min) * (-f.abs() / f_ref).exp()),
        }
    }
}

/// The admittance model (3) with its state `(x_c, x_c')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Admittance {
    mass: Vector2<f64>,
    damping: Damping,
    x: Vector2<f64>,
    v: Vector2<f64>,
    last_damping: Vector2<f64>,
}

impl Admittance {
    /// An admittance of inertia `mass` (kg, per axis) and damping `damping`, at rest at `x0`.
    pub fn new(mass: Vector2<f64>, damping: Damping, x0: Vector2<f64>) -> Result<Self> {
        for m in mass.iter() {
            ensure_positive("mass", *m)?;
        }
        damping.validate()?;
        ensure_finite("x0", x0.as_slice())?;
        Ok(Self {
            mass,
            damping,
            x: x0,
            v: Vector2::zeros(),
            last_damping: damping.at(&Vector2::zeros()),
        })
    }

    /// The commanded position `x_c`.
    pub fn position(&self) -> &Vector2<f64> {
        &self.x
    }

    /// The commanded velocity `x_c'`.
    pub fn velocity(&self) -> &Vector2<f64> {
        &self.v
    }

    /// The damping used at the last step.
    pub fn last_damping(&self) -> &Vector2<f64> {
        &self.last_damping
    }

    /// Restarts at rest at `x0`.
    pub fn reset(&mut self, x0: Vector2<f64>) {
        self.x = x0;
        self.v = Vector2::zeros();
    }

    /// One step of (3) over `dt`: the sensed force `force`, the desired motion `(x_d, x_d')`
    /// (`x_d'' = 0`, F5) and the stiffness `k` (per axis, N/m; zero for C1 and C2). A
    /// non-finite input leaves the state unchanged.
    #[inline]
    pub fn step(
        &mut self,
        dt: f64,
        force: &Vector2<f64>,
        x_d: &Vector2<f64>,
        v_d: &Vector2<f64>,
        k: &Vector2<f64>,
    ) {
        let b = self.damping.at(force);
        let acc = Vector2::from_fn(|i, _| {
            (force[i] - b[i] * (self.v[i] - v_d[i]) - k[i] * (self.x[i] - x_d[i])) / self.mass[i]
        });
        let v = self.v + acc * dt;
        let x = self.x + v * dt;
        if v.iter().chain(x.iter()).all(|s| s.is_finite()) {
            self.v = v;
            self.x = x;
            self.last_damping = b;
        }
    }
}

/// The closed-loop inverse kinematics (5) of an `N`-joint arm, with its state `q_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clik<const N: usize> {
    gain: f64,
    q: SVector<f64, N>,
}

impl<const N: usize> Clik<N> {
    /// Gain `K_c = gain I` (1/(m^2 s) times rad: the CLIK's error decays at
    /// `gain * sigma_i^2` for the Jacobian's singular values `sigma_i`), starting at `q0`.
    pub fn new(gain: f64, q0: SVector<f64, N>) -> Result<Self> {
        ensure_positive("clik_gain", gain)?;
        ensure_finite("q0", q0.as_slice())?;
        Ok(Self { gain, q: q0 })
    }

    /// The joint command `q_c`.
    pub fn position(&self) -> &SVector<f64, N> {
        &self.q
    }

    /// Restarts at `q0`.
    pub fn reset(&mut self, q0: SVector<f64, N>) {
        self.q = q0;
    }

    /// `q_c' = K_c J^T(q_c) (x_c - psi(q_c))`, the integrand of (5), for the task target
    /// `x_c` (3-D position of the arm's task point).
    #[inline]
    pub fn rate(&self, arm: &SerialArm<N>, x_c: &Vector3<f64>) -> SVector<f64, N> {
        let (p, _) = arm.forward_kinematics(&self.q);
        arm.human_torque(&self.q, &((x_c - p) * self.gain))
    }

    /// One step over `dt`: returns `(q_c, q_c')` at the start of the step (the inner loop's
    /// reference for this sample) and advances `q_c` by forward Euler.
    #[inline]
    pub fn step(
        &mut self,
        arm: &SerialArm<N>,
        x_c: &Vector3<f64>,
        dt: f64,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let rate = self.rate(arm, x_c);
        let out = (self.q, rate);
        let next = self.q + rate * dt;
        if next.iter().all(|v| v.is_finite()) {
            self.q = next;
        }
        out
    }
}
