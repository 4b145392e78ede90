//! The FES / motor split of `N` joints: one optional [`Allocator`] per joint, the estimate of
//! the muscle states it integrates from the stimulation it applied, and the horizon buffers
//! it fills from the law's prediction. It implements the computed-torque law's
//! [`TorqueSplit`] (the law knows the trait, not the allocation).
//!
//! Every allocation period (the allocator's step `delta`) each joint's allocator receives the
//! torque demand predicted along the desired motion over its horizon and the muscles' torque
//! gains there (paper 000's Table 1 (1c)); it returns the stimulation, held until the next
//! allocation. At every control step the motor supplies the demand minus the estimated FES
//! torque (eq. (27): the motor takes the remainder), saturated.

use nalgebra::{SMatrix, SVector};

use super::{Allocation, AllocationInput, AllocationSettings, Allocator};
use crate::control::hybrid::TorqueSplit;
use crate::error::{ensure_finite, ExoError, Result};
use crate::model::MuscleParams;

/// One allocation as recorded by [`FesMotorSplit`] (diagnostics; recording is off unless a
/// capacity is reserved with [`FesMotorSplit::record_allocations`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationRecord {
    /// Time of the allocation (s).
    pub t: f64,
    /// Joint index.
    pub joint: usize,
    /// The allocation.
    pub allocation: Allocation,
    /// Wall time of the solve (microseconds; diagnostics only, never fed back).
    pub micros: f64,
}

/// The FES / motor split of `N` joints: one optional allocator per joint (a joint without one
/// is motor-only), the estimate of the muscle states, the horizon buffers.
#[derive(Debug)]
pub struct FesMotorSplit<const N: usize> {
    muscles: [[MuscleParams; 2]; N],
    motor_limit: SVector<f64, N>,
    allocators: [Option<Allocator>; N],
    period: f64,
    horizon: usize,
    initial_activation: SMatrix<f64, N, 2>,
    initial_fatigue: SMatrix<f64, N, 2>,
    activation: SMatrix<f64, N, 2>,
    fatigue: SMatrix<f64, N, 2>,
    stimulation: SMatrix<f64, N, 2>,
    t_last: Option<f64>,
    next_allocation: f64,
    demand: Vec<f64>,
    gains: Vec<f64>,
    last: [Option<Allocation>; N],
    rejected: u64,
    records: Vec<AllocationRecord>,
}

impl<const N: usize> FesMotorSplit<N> {
    /// A split with an allocator for each joint where `allocate[i]`; every allocator is built
    /// from `settings` with that joint's muscles and motor limit
    /// ([`AllocationSettings::config`]: a `torque_scale` the settings leave open is that
    /// joint's [`super::default_torque_scale`], one the user gave applies to every joint).
    /// `settings.step` is the allocation period.
    pub fn new(
        muscles: [[MuscleParams; 2]; N],
        motor_limit: SVector<f64, N>,
        allocate: [bool; N],
        settings: &AllocationSettings,
    ) -> Result<Self> {
        let mut allocators: [Option<Allocator>; N] = core::array::from_fn(|_| None);
        for i in 0..N {
            // Checked for every joint, allocating or not: the settings are the caller's.
            let config = settings.config(muscles[i], motor_limit[i])?;
            if allocate[i] {
                allocators[i] = Some(Allocator::new(config)?);
            }
        }
        let h = settings.horizon;
        Ok(Self {
            muscles,
            motor_limit,
            allocators,
            period: settings.step,
            horizon: h,
            initial_activation: SMatrix::zeros(),
            initial_fatigue: SMatrix::repeat(1.0),
            activation: SMatrix::zeros(),
            fatigue: SMatrix::repeat(1.0),
            stimulation: SMatrix::zeros(),
            t_last: None,
            next_allocation: f64::NEG_INFINITY,
            demand: vec![0.0; N * h],
            gains: vec![0.0; 2 * N * h],
            last: [None; N],
            rejected: 0,
            records: Vec::new(),
        })
    }

    /// Reserves room for `capacity` allocation records (taken now, so that recording never
    /// allocates in a step); records beyond it are dropped. `0` turns recording off.
    pub fn record_allocations(&mut self, capacity: usize) {
        self.records = Vec::with_capacity(capacity);
    }

    /// The recorded allocations.
    pub fn records(&self) -> &[AllocationRecord] {
        &self.records
    }

    /// Sets the muscle-state estimate a run starts from (and [`Self::reset`] returns to):
    /// activation and fatigue per joint and side (`[extensor, flexor]`), each in `[0, 1]`.
    pub fn set_initial_muscle_state(
        &mut self,
        activation: SMatrix<f64, N, 2>,
        fatigue: SMatrix<f64, N, 2>,
    ) -> Result<()> {
        for (name, v) in [("activation", &activation), ("fatigue", &fatigue)] {
            ensure_finite(name, v.as_slice())?;
            if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                return Err(ExoError::invalid(name, "must lie in [0, 1]"));
            }
        }
        self.initial_activation = activation;
        self.initial_fatigue = fatigue;
        self.activation = activation;
        self.fatigue = fatigue;
        Ok(())
    }

    /// Returns to the initial muscle estimate; forgets plans and counters.
    pub fn reset(&mut self) {
        self.activation = self.initial_activation;
        self.fatigue = self.initial_fatigue;
        self.stimulation = SMatrix::zeros();
        self.t_last = None;
        self.next_allocation = f64::NEG_INFINITY;
        self.last = [None; N];
        self.rejected = 0;
        self.records.clear();
        for a in self.allocators.iter_mut().flatten() {
            a.reset();
        }
    }

    /// The estimated activation and fatigue per joint and side.
    pub fn muscle_estimate(&self) -> (&SMatrix<f64, N, 2>, &SMatrix<f64, N, 2>) {
        (&self.activation, &self.fatigue)
    }

    /// The stimulation being applied.
    pub fn stimulation(&self) -> &SMatrix<f64, N, 2> {
        &self.stimulation
    }

    /// Replaces the stimulation the muscle estimate integrates from now on (and the MPC's
    /// "previous stimulation"), for a controller that computes the stimulation itself and uses
    /// the split for its shares only (the NN-ILC). Values are clipped to `[0, 1]`; non-finite
    /// ones become 0.
    pub fn override_stimulation(&mut self, stimulation: &SMatrix<f64, N, 2>) {
        self.stimulation = stimulation.map(|v| {
            if v.is_finite() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        });
    }

    /// Joint `i`'s allocator (`None` where that joint gets no FES, or `i >= N`).
    pub fn allocator(&self, i: usize) -> Option<&Allocator> {
        self.allocators.get(i).and_then(Option::as_ref)
    }

    /// The last allocation of joint `i` (`None` before the first or for a motor-only joint).
    pub fn last_allocation(&self, i: usize) -> Option<&Allocation> {
        self.last.get(i).and_then(|a| a.as_ref())
    }

    /// Per joint `(allocations, fallbacks)`; plus allocations rejected for invalid input.
    pub fn counters(&self) -> ([(u64, u64); N], u64) {
        let mut out = [(0, 0); N];
        for (o, a) in out.iter_mut().zip(self.allocators.iter()) {
            if let Some(a) = a {
                *o = a.counters();
            }
        }
        (out, self.rejected)
    }

    /// The allocation period (s) and horizon length.
    pub fn timing(&self) -> (f64, usize) {
        (self.period, self.horizon)
    }

    fn advance_estimate(&mut self, t: f64) {
        if let Some(t_last) = self.t_last {
            let dt = t - t_last;
            if dt > 0.0 && dt.is_finite() {
                for i in 0..N {
                    for side in 0..2 {
                        let m = &self.muscles[i][side];
                        let a = self.activation[(i, side)];
                        self.fatigue[(i, side)] = m.fatigue_step(self.fatigue[(i, side)], a, dt).0;
                        self.activation[(i, side)] =
                            m.activation_step(a, self.stimulation[(i, side)], dt);
                    }
                }
            }
        }
        self.t_last = Some(t);
    }

    /// The estimated net FES torque per joint at `(theta, theta')`.
    pub fn fes_torque(
        &self,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| {
            (0..2)
                .map(|s| {
                    self.muscles[i][s].torque(
                        self.fatigue[(i, s)],
                        self.activation[(i, s)],
                        theta[i],
                        theta_dot[i],
                    )
                })
                .sum()
        })
    }

    /// One control step at `t`: advances the muscle estimate, re-allocates when due (with
    /// `predict(t_k) = (demand, theta_d, theta_d')` along the horizon), and returns
    /// `(stimulation, motor torque)` for the demand `tau_d` at the measured joint state.
    pub fn split(
        &mut self,
        t: f64,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        tau_d: &SVector<f64, N>,
        mut predict: impl FnMut(f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>),
    ) -> (SMatrix<f64, N, 2>, SVector<f64, N>) {
        self.advance_estimate(t);
        if t + 1e-9 * self.period >= self.next_allocation {
            self.allocate(t, &mut predict);
            // Keep a fixed grid: the next allocation one period after this one was due.
            self.next_allocation = if self.next_allocation.is_finite() {
                (self.next_allocation + self.period).max(t + 0.5 * self.period)
            } else {
                t + self.period
            };
        }
        let fes = self.fes_torque(theta, theta_dot);
        let motor = SVector::<f64, N>::from_fn(|i, _| {
            let v = tau_d[i] - fes[i];
            if v.is_finite() {
                v.clamp(-self.motor_limit[i], self.motor_limit[i])
            } else {
                0.0
            }
        });
        (self.stimulation, motor)
    }

    fn allocate(
        &mut self,
        t: f64,
        predict: &mut impl FnMut(f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>),
    ) {
        if self.allocators.iter().all(|a| a.is_none()) {
            return;
        }
        let h = self.horizon;
        for k in 1..=h {
            let (demand, q, qd) = predict(t + k as f64 * self.period);
            for i in 0..N {
                self.demand[i * h + k - 1] = demand[i];
                for s in 0..2 {
                    self.gains[(2 * i + s) * h + k - 1] =
                        self.muscles[i][s].torque_gain(q[i], qd[i]);
                }
            }
        }
        for i in 0..N {
            let Some(alloc) = self.allocators[i].as_mut() else {
                continue;
            };
            let input = AllocationInput {
                demand: &self.demand[i * h..(i + 1) * h],
                gains: [
                    &self.gains[2 * i * h..(2 * i + 1) * h],
                    &self.gains[(2 * i + 1) * h..(2 * i + 2) * h],
                ],
                activation: [
                    self.activation[(i, 0)].clamp(0.0, 1.0),
                    self.activation[(i, 1)].clamp(0.0, 1.0),
                ],
                fatigue: [
                    self.fatigue[(i, 0)].clamp(0.0, 1.0),
                    self.fatigue[(i, 1)].clamp(0.0, 1.0),
                ],
                previous: [self.stimulation[(i, 0)], self.stimulation[(i, 1)]],
            };
            let started = std::time::Instant::now();
            match alloc.step(&input) {
                Ok(a) => {
                    self.stimulation[(i, 0)] = a.stimulation[0];
                    self.stimulation[(i, 1)] = a.stimulation[1];
                    self.last[i] = Some(a);
                    if self.records.len() < self.records.capacity() {
                        self.records.push(AllocationRecord {
                            t,
                            joint: i,
                            allocation: a,
                            micros: started.elapsed().as_secs_f64() * 1e6,
                        });
                    }
                }
                Err(_) => {
                    // Non-finite predictions (from a non-finite measurement): no stimulation
                    // this period; the motor takes the whole demand.
                    self.stimulation[(i, 0)] = 0.0;
                    self.stimulation[(i, 1)] = 0.0;
                    self.rejected += 1;
                }
            }
        }
    }
}

impl<const N: usize> TorqueSplit<N> for FesMotorSplit<N> {
    fn split<P>(
        &mut self,
        t: f64,
        theta: &SVector<f64, N>,
        theta_dot: &SVector<f64, N>,
        tau_d: &SVector<f64, N>,
        predict: P,
    ) -> (SMatrix<f64, N, 2>, SVector<f64, N>)
    where
        P: FnMut(f64) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>),
    {
        FesMotorSplit::split(self, t, theta, theta_dot, tau_d, predict)
    }

    fn reset(&mut self) {
        FesMotorSplit::reset(self);
    }
}
