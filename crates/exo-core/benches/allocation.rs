//! Allocation step timing (paper 000, issue 5): build once, update + solve per step, at
//! horizons 10, 20 and 40, for the frozen-fatigue QP and the SQP (with Clarabel and with
//! exoctl's interior-point method, `allocation::ipm`) and the Table 1
//! gradient method. Reports median, 99th percentile and worst case in microseconds and the
//! heap allocations per allocation (a counting global allocator), and a hash of the bits of
//! every output (stimulation, torques, share, cost, iterations and the plan): two builds
//! whose hashes agree gave bit-identical allocations on the whole sequence.
//!
//! Run: `cargo bench -p exo-core --bench allocation` (add `-- --quick` for a short run;
//! `--horizon H`, `--solver NAME` (a substring of the solver's name, e.g. `frozen`, `SQP`,
//! `gradient`) and `--steps N` select one case, e.g. for
//! `valgrind --tool=callgrind --toggle-collect='*Allocator*step*'`); `--dump FILE` writes the
//! hashed outputs, one allocation a line (solver, horizon, step, then every value), to compare
//! two builds value by value.

#![allow(unsafe_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use exo_core::allocation::{
    AllocationInput, AllocationSolver, AllocationStatus, Allocator, AllocatorConfig, Formulation,
};
use exo_core::model::SitToStandExo;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A knee allocation sequence along a rise: demand and gains over the horizon drift with
/// time, fatigue decreases slowly, the activation follows the previous stimulation.
struct Sequence {
    exo: SitToStandExo,
    h: usize,
    dt: f64,
}

impl Sequence {
    /// Not inlined, so that callgrind can subtract the input generation from an allocation.
    #[inline(never)]
    fn fill(&self, step: usize, demand: &mut [f64], gains: &mut [Vec<f64>; 2]) {
        let t0 = step as f64 * self.dt;
        for k in 1..=self.h {
            let t = t0 + k as f64 * self.dt;
            let phase = (t / 6.0).fract();
            let theta = -1.57 + 1.5 * (std::f64::consts::PI * phase).sin();
            demand[k - 1] =
                40.0 + 80.0 * (1.0 - phase) * (2.0 * std::f64::consts::PI * phase).cos().abs();
            for (g, muscle) in gains.iter_mut().zip(&self.exo.muscles[0]) {
                g[k - 1] = muscle.torque_gain(theta, 0.3);
            }
        }
    }
}

/// FNV-1a over 64-bit words (the bits of the outputs, in order).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn add(&mut self, word: u64) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let option = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let quick = args.iter().any(|a| a == "--quick");
    let steps = option("--steps")
        .and_then(|s| s.parse().ok())
        .unwrap_or(if quick { 200 } else { 2000 });
    let horizons: Vec<usize> = option("--horizon")
        .and_then(|s| s.parse().ok())
        .map_or(vec![10, 20, 40], |h| vec![h]);
    let only = option("--solver");
    let mut dump = option("--dump").map(|path| {
        std::io::BufWriter::new(std::fs::File::create(path).expect("--dump: cannot create"))
    });
    let exo = SitToStandExo::sit_to_stand();
    println!("| solver | horizon | median us | p99 us | worst us | heap allocations per allocation | QPs or iterations (mean, interior-point iterations) | fallbacks | output bits (FNV-1a) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for h in horizons {
        for (name, solver) in [
            (
                "Clarabel frozen-fatigue QP",
                AllocationSolver::Clarabel(Formulation::FrozenFatigue),
            ),
            (
                "Clarabel SQP (stops at du < 1e-4)",
                AllocationSolver::Clarabel(Formulation::Sqp {
                    max_iterations: 5,
                    tolerance: 1e-4,
                }),
            ),
            (
                "Interior frozen-fatigue QP",
                AllocationSolver::Interior(Formulation::FrozenFatigue),
            ),
            (
                "Interior SQP (stops at du < 1e-4)",
                AllocationSolver::Interior(Formulation::Sqp {
                    max_iterations: 5,
                    tolerance: 1e-4,
                }),
            ),
            (
                "Table 1 gradient",
                AllocationSolver::Gradient {
                    max_iterations: 200,
                    tolerance: 1e-10,
                },
            ),
        ] {
            if only.as_deref().is_some_and(|o| !name.contains(o)) {
                continue;
            }
            let mut config = AllocatorConfig::new(exo.muscles[0], exo.motor_limit[0]);
            config.horizon = h;
            config.solver = solver;
            let mut alloc = Allocator::new(config).unwrap();
            let seq = Sequence {
                exo,
                h,
                dt: config.step,
            };
            let mut demand = vec![0.0; h];
            let mut gains = [vec![0.0; h], vec![0.0; h]];
            let (mut a, mut mu, mut prev) = ([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]);
            let mut times = Vec::with_capacity(steps);
            let mut heap = Vec::with_capacity(steps);
            let mut iterations = 0u64;
            let mut inner = 0u64;
            let mut fallbacks = 0;
            let mut bits = Fnv::default();
            for step in 0..steps {
                seq.fill(step, &mut demand, &mut gains);
                let input = AllocationInput {
                    demand: &demand,
                    gains: [&gains[0], &gains[1]],
                    activation: a,
                    fatigue: mu,
                    previous: prev,
                };
                let before = ALLOCATIONS.load(Ordering::Relaxed);
                let start = Instant::now();
                let out = alloc.step(&input).unwrap();
                let elapsed = start.elapsed().as_secs_f64() * 1e6;
                heap.push(ALLOCATIONS.load(Ordering::Relaxed) - before);
                times.push(elapsed);
                iterations += u64::from(out.iterations);
                inner += u64::from(out.inner_iterations);
                if out.status == AllocationStatus::Fallback {
                    fallbacks += 1;
                }
                for v in [out.fes_torque, out.motor_torque, out.share, out.cost]
                    .iter()
                    .chain(&out.stimulation)
                    .chain(alloc.plan(0))
                    .chain(alloc.plan(1))
                {
                    bits.add(v.to_bits());
                }
                bits.add(u64::from(out.iterations) << 32 | u64::from(out.inner_iterations));
                if let Some(file) = dump.as_mut() {
                    use std::io::Write;
                    let mut line = format!("{name}\t{h}\t{step}");
                    for v in [out.fes_torque, out.motor_torque, out.share, out.cost]
                        .iter()
                        .chain(&out.stimulation)
                        .chain(alloc.plan(0))
                        .chain(alloc.plan(1))
                    {
                        line += &format!("\t{v:e}");
                    }
                    line += &format!("\t{}\t{}", out.iterations, out.inner_iterations);
                    writeln!(file, "{line}").expect("--dump: cannot write");
                }
                for m in 0..2 {
                    let muscle = exo.muscles[0][m];
                    mu[m] = muscle.fatigue_step(mu[m], a[m], config.step).0;
                    a[m] = muscle.activation_step(a[m], out.stimulation[m], config.step);
                }
                prev = out.stimulation;
            }
            let warm = &mut times[10..].to_vec();
            warm.sort_by(f64::total_cmp);
            let mut hs = heap[10..].to_vec();
            hs.sort_unstable();
            println!(
                "| {name} | {h} | {:.1} | {:.1} | {:.1} | {}-{} | {:.2} ({:.1} IPM) | {fallbacks} | {:016x} |",
                percentile(warm, 0.5),
                percentile(warm, 0.99),
                warm[warm.len() - 1],
                hs[0],
                hs[hs.len() - 1],
                iterations as f64 / steps as f64,
                inner as f64 / steps as f64,
                bits.0,
            );
        }
    }
}
