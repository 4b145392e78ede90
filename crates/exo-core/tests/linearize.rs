//! `linearize` (continuous and sampled closed-loop Jacobians) on systems whose eigenvalues are
//! known in closed form: a mass-spring-damper under PD, a double integrator under sampled PD
//! (the zero-order-hold map written out by hand), and a pendulum under PID about its hanging
//! and its inverted equilibrium (the `sin` linearised, the law's integral state included).
//! The expected matrices are written from the equations, not from the code under test; the
//! sampled ones use nalgebra's matrix exponential, not RK4 and not finite differences.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::ContinuousController;
use exo_core::model::Plant;
use exo_core::sim::ClosedLoop;
use nalgebra::{Complex, Matrix2, Matrix3, SMatrix, SVector, Vector1, Vector2, Vector3};

mod support;
use support::{NoReference as Hold, Zero};

/// `m x'' + c x' + k x = u` (k = 0: a double integrator).
struct Msd {
    m: f64,
    c: f64,
    k: f64,
}
/// `2 x'' + x' + 50 x = u`.
const MSD: Msd = Msd {
    m: 2.0,
    c: 1.0,
    k: 50.0,
};

impl Plant<2, 1> for Msd {
    fn derivative(&self, _t: f64, x: &Vector2<f64>, u: &Vector1<f64>) -> Vector2<f64> {
        Vector2::new(x[1], (u[0] - self.c * x[1] - self.k * x[0]) / self.m)
    }
}

/// `I theta'' = u - b theta' - m g l sin(theta)`, theta = 0 hanging.
struct Pendulum {
    inertia: f64,
    b: f64,
    mgl: f64,
}
impl Plant<2, 1> for Pendulum {
    fn derivative(&self, _t: f64, x: &Vector2<f64>, u: &Vector1<f64>) -> Vector2<f64> {
        Vector2::new(
            x[1],
            (u[0] - self.b * x[1] - self.mgl * x[0].sin()) / self.inertia,
        )
    }
}

/// `u = kp (r - x) - kd x' + ki z`, `z' = r - x` (no integral state when `NC = 0`).
struct Pid<const NC: usize> {
    target: f64,
    kp: f64,
    kd: f64,
    ki: f64,
}
impl<const NC: usize> ContinuousController<2, 1, NC> for Pid<NC> {
    type Reference = Zero;
    fn initial_state(&self) -> SVector<f64, NC> {
        SVector::zeros()
    }
    fn evaluate(
        &self,
        _t: f64,
        y: &Vector2<f64>,
        xc: &SVector<f64, NC>,
        _r: &Zero,
    ) -> (Vector1<f64>, SVector<f64, NC>) {
        let e = self.target - y[0];
        let integral = if NC > 0 { self.ki * xc[0] } else { 0.0 };
        let mut rate = SVector::<f64, NC>::zeros();
        if NC > 0 {
            rate[0] = e;
        }
        (Vector1::new(self.kp * e - self.kd * y[1] + integral), rate)
    }
}

/// The PD(+I) law with `kp = 150`, `kd = 15` (with [`MSD`]: `s^2 + 8 s + 100`).
fn pd150<const NC: usize>(target: f64, ki: f64) -> Pid<NC> {
    Pid {
        target,
        kp: 150.0,
        kd: 15.0,
        ki,
    }
}

const LIMIT: f64 = 1e9;

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| (a.re, a.im).partial_cmp(&(b.re, b.im)).unwrap());
    v
}

/// Eigenvalues, sorted (nalgebra's Schur decomposition needs a concrete size).
trait Eigen {
    fn eigenvalues(&self) -> Vec<Complex<f64>>;
}
impl Eigen for Matrix2<f64> {
    fn eigenvalues(&self) -> Vec<Complex<f64>> {
        sorted(self.complex_eigenvalues().iter().copied().collect())
    }
}
impl Eigen for Matrix3<f64> {
    fn eigenvalues(&self) -> Vec<Complex<f64>> {
        sorted(self.complex_eigenvalues().iter().copied().collect())
    }
}

fn eigenvalues(m: &impl Eigen) -> Vec<Complex<f64>> {
    m.eigenvalues()
}

fn assert_close<const R: usize, const C: usize>(
    got: &SMatrix<f64, R, C>,
    want: &SMatrix<f64, R, C>,
    rel: f64,
) {
    let err = (got - want).abs().max();
    assert!(
        err <= rel * want.abs().max(),
        "error {err:.3e}\n got {got}\n want {want}"
    );
}

/// The zero-order-hold discretisation `(e^{A T}, int_0^T e^{A s} ds B)` of `x' = A x + B u`,
/// from the exponential of the augmented matrix `[[A, B], [0, 0]] T`.
fn zoh(a: &Matrix2<f64>, b: &Vector2<f64>, period: f64) -> (Matrix2<f64>, Vector2<f64>) {
    let mut aug = Matrix3::zeros();
    aug.fixed_view_mut::<2, 2>(0, 0).copy_from(a);
    aug.fixed_view_mut::<2, 1>(0, 2).copy_from(b);
    let e = (aug * period).exp();
    (
        e.fixed_view::<2, 2>(0, 0).into(),
        e.fixed_view::<2, 1>(0, 2).into(),
    )
}

/// The closed loop of `law` on `plant` holding the reference, its command limited to `limit`.
fn held_loop<'a, P, C, const NX: usize, const NC: usize, const NA: usize>(
    plant: &'a P,
    law: &'a C,
    limit: f64,
) -> ClosedLoop<'a, P, C, Hold, NX, NC, 1>
where
    P: Plant<NX, 1>,
    C: ContinuousController<NX, 1, NC, Reference = Zero>,
{
    ClosedLoop::new::<NA>(plant, law, &Hold, Vector1::new(limit)).unwrap()
}

#[test]
fn mass_spring_damper_under_pd_has_its_closed_form_poles() {
    // m s^2 + (c + kd) s + (k + kp) = 0 -> s^2 + 8 s + 100 = 0 -> s = -4 +- j sqrt(84).
    let plant = MSD;
    let law = pd150::<0>(0.0, 0.0);
    let z = SVector::<f64, 2>::zeros();
    let j = held_loop::<_, _, 2, 0, 2>(&plant, &law, LIMIT).continuous_jacobian(0.0, &z);
    assert_close(&j, &Matrix2::new(0.0, 1.0, -100.0, -8.0), 1e-8);
    let eig = eigenvalues(&j);
    let w = 84.0f64.sqrt();
    for (got, want) in eig
        .iter()
        .zip([Complex::new(-4.0, -w), Complex::new(-4.0, w)])
    {
        assert!((got - want).norm() < 1e-7, "{eig:?}");
    }
}

#[test]
fn double_integrator_under_sampled_pd_has_the_zero_order_hold_map() {
    // x+ = (Phi - Gamma K) x with Phi = [[1, T], [0, 1]], Gamma = [T^2 / 2m, T / m]: written out.
    let (m, kp, kd, period) = (0.5, 400.0, 8.0, 0.02);
    let plant = Msd { m, c: 0.0, k: 0.0 };
    let law = Pid::<0> {
        target: 0.0,
        kp,
        kd,
        ki: 0.0,
    };
    let t2 = period * period / (2.0 * m);
    let want = Matrix2::new(
        1.0 - kp * t2,
        period - kd * t2,
        -kp * period / m,
        1.0 - kd * period / m,
    );
    // Eigenvalues of a 2x2 from its trace and determinant.
    let (tr, det) = (want.trace(), want.determinant());
    let disc = Complex::new(tr * tr / 4.0 - det, 0.0).sqrt();
    let expected = sorted(vec![tr / 2.0 + disc, tr / 2.0 - disc]);
    let z = SVector::<f64, 2>::new(0.01, -0.02);
    let j = held_loop::<_, _, 2, 0, 2>(&plant, &law, LIMIT)
        .sampled_jacobian(0.0, &z, period, 1e-3)
        .unwrap();
    // RK4 is exact on this polynomial flow: rounding only.
    assert_close(&j, &want, 1e-9);
    for (got, want) in eigenvalues(&j).iter().zip(&expected) {
        assert!((got - want).norm() < 1e-8, "{got} vs {want}");
    }
    // det = 1 - kd T / m + kp T^2 / 2m = 0.84: a complex pair inside the unit circle. With
    // kd T / m = 2.4 the determinant is -1.24 and a real eigenvalue leaves it (Jury).
    assert!((det - (1.0 - kd * period / m + kp * t2)).abs() < 1e-12);
    assert!(eigenvalues(&j)
        .iter()
        .all(|l| (l.norm() - det.sqrt()).abs() < 1e-8));
    let fast = Pid::<0> { kd: 60.0, ..law };
    let j = held_loop::<_, _, 2, 0, 2>(&plant, &fast, LIMIT)
        .sampled_jacobian(0.0, &z, period, 1e-3)
        .unwrap();
    assert!(eigenvalues(&j).iter().any(|l| l.norm() > 1.0));
}

fn pendulum_case(hanging: bool) {
    let (inertia, b, mgl) = (0.3, 0.1, 4.0);
    let plant = Pendulum { inertia, b, mgl };
    let (kp, kd, ki) = (30.0, 3.0, 20.0);
    let theta0 = if hanging { 0.0 } else { std::f64::consts::PI };
    let law = Pid::<1> {
        target: theta0,
        kp,
        kd,
        ki,
    };
    // The equilibrium: theta = theta0 at rest, the integral at zero (sin(theta0) = 0).
    let z = SVector::<f64, 3>::new(theta0, 0.0, 0.0);
    let g = if hanging { mgl } else { -mgl }; // d/dtheta of mgl sin(theta) at theta0
    let a_cl = Matrix3::new(
        0.0,
        1.0,
        0.0,
        -(g + kp) / inertia,
        -(b + kd) / inertia,
        ki / inertia,
        -1.0,
        0.0,
        0.0,
    );
    let j = held_loop::<_, _, 2, 1, 3>(&plant, &law, LIMIT).continuous_jacobian(0.0, &z);
    assert_close(&j, &a_cl, 1e-7);
    // Each eigenvalue is a root of I s^3 + (b + kd) s^2 + (g + kp) s + ki.
    for s in eigenvalues(&j) {
        let p = inertia * s * s * s + (b + kd) * s * s + (g + kp) * s + ki;
        assert!(p.norm() < 1e-6 * (1.0 + s.norm().powi(3)), "{s}: {p}");
    }
    // Routh-Hurwitz for the cubic: stable iff (b + kd)(g + kp) > I ki.
    let stable = (b + kd) * (g + kp) > inertia * ki;
    assert_eq!(eigenvalues(&j).iter().all(|s| s.re < 0.0), stable);

    // Sampled at T: plant by its ZOH map about theta0, the integral by forward Euler:
    // [x; z]+ = [[Phi - Gamma [kp, kd], Gamma ki], [-T, 0, 1]] [x; z].
    let period = 5e-3;
    let a_p = Matrix2::new(0.0, 1.0, -g / inertia, -b / inertia);
    let (phi, gamma) = zoh(&a_p, &Vector2::new(0.0, 1.0 / inertia), period);
    let mut want = Matrix3::zeros();
    let closed = phi - gamma * nalgebra::RowVector2::new(kp, kd);
    want.fixed_view_mut::<2, 2>(0, 0).copy_from(&closed);
    want.fixed_view_mut::<2, 1>(0, 2).copy_from(&(gamma * ki));
    want[(2, 0)] = -period;
    want[(2, 2)] = 1.0;
    let j = held_loop::<_, _, 2, 1, 3>(&plant, &law, LIMIT)
        .sampled_jacobian(0.0, &z, period, 2.5e-4)
        .unwrap();
    assert_close(&j, &want, 1e-7);
    let (got, want) = (eigenvalues(&j), eigenvalues(&want));
    for (a, b) in got.iter().zip(&want) {
        assert!((a - b).norm() < 1e-7, "{got:?} vs {want:?}");
    }
}

#[test]
fn pendulum_under_pid_about_the_hanging_equilibrium() {
    pendulum_case(true);
}

#[test]
fn pendulum_under_pid_about_the_inverted_equilibrium() {
    pendulum_case(false);
}

#[test]
fn saturation_at_the_operating_point_cuts_the_feedback() {
    // A command saturated at the operating point has zero local gain: the open-loop poles.
    let plant = MSD;
    let law = pd150::<0>(10.0, 0.0); // far: u = 1500 N against a 1 N limit
    let j =
        held_loop::<_, _, 2, 0, 2>(&plant, &law, 1.0).continuous_jacobian(0.0, &Vector2::zeros());
    assert_close(&j, &Matrix2::new(0.0, 1.0, -25.0, -0.5), 1e-8);
}

#[test]
fn one_actuator_limit_rule_for_every_engine_and_linearisation() {
    // Infinite or negative limits are refused, naming u_limit, by the sampled and continuous
    // engines and by both Jacobians (the sampled one used to accept an infinite limit).
    use exo_core::control::sampled;
    use exo_core::sim::{simulate, simulate_continuous, IdentitySensor, Rk4};
    use exo_core::sim::{SimConfig, TrajectoryLog};
    let plant = MSD;
    let law = pd150::<1>(0.1, 1.0);
    let config = SimConfig::new(0.1, 1e-3);
    let rows = config.counts().unwrap().rows;
    let z = Vector3::zeros();
    for bad in [f64::INFINITY, -1.0, f64::NAN] {
        let limit = Vector1::new(bad);
        let errors = [
            ClosedLoop::<_, _, _, 2, 1, 1>::new::<3>(&plant, &law, &Hold, limit)
                .map(|c| c.continuous_jacobian(0.0, &z))
                .map(|_| ()),
            ClosedLoop::<_, _, _, 2, 1, 1>::new::<3>(&plant, &law, &Hold, limit)
                .and_then(|c| c.sampled_jacobian(0.0, &z, 1e-2, 1e-3))
                .map(|_| ()),
            simulate_continuous::<_, _, _, _, 2, 1, 1, 3>(
                &plant,
                &law,
                &Hold,
                &mut Rk4,
                &Vector2::zeros(),
                &limit,
                &config,
                &mut TrajectoryLog::new(rows, 3, 1, 0),
            )
            .map(|_| ()),
            simulate(
                &plant,
                &mut sampled(Pid::<1> { ..law }),
                &Hold,
                &mut IdentitySensor,
                &mut Rk4,
                &Vector2::zeros(),
                &limit,
                &config,
                &mut TrajectoryLog::new(rows, 2, 1, 0),
            )
            .map(|_| ()),
        ];
        for (i, e) in errors.into_iter().enumerate() {
            let msg = e.expect_err("a bad u_limit is refused").to_string();
            assert!(msg.contains("u_limit"), "case {i}, limit {bad}: {msg}");
        }
    }
}
