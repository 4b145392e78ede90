//! Winter's normative sagittal gait (normal cadence), the default shape of [`super::GaitReference`].
//!
//! Source: D. A. Winter, *Biomechanics and Motor Control of Human Gait* (normal cadence, cycle
//! 1.14 s at 1.33 m/s), as shipped in the public repository mechmotum/gait-closed-loop-id
//! (`data/Winter_normal.csv`). Flexion positive, degrees, every 2 % of the cycle from 0 % to
//! 98 %: the 100 % row is dropped because the published cycle does not close (it differs from
//! the 0 % row by 0.32 deg at the hip and 1.76 deg at the knee) and a periodic fit needs one
//! sample per phase.

/// Hip flexion, degrees, at 0, 2, ..., 98 % of the gait cycle.
#[rustfmt::skip]
pub const HIP_FLEXION_DEG: [f64; 50] = [
    19.33, 18.92, 18.45, 17.94, 17.30, 16.40, 15.18, 13.67, 11.97, 10.21,
    8.48, 6.74, 4.94, 3.13, 1.42, -0.13, -1.54, -2.87, -4.12, -5.30,
    -6.40, -7.43, -8.39, -9.27, -10.02, -10.61, -10.95, -10.91, -10.31, -9.00,
    -6.95, -4.25, -1.05, 2.42, 5.93, 9.22, 12.11, 14.55, 16.53, 18.13,
    19.45, 20.54, 21.38, 21.84, 21.87, 21.50, 20.84, 20.09, 19.50, 19.18,
];

/// Knee flexion, degrees, at 0, 2, ..., 98 % of the gait cycle.
#[rustfmt::skip]
pub const KNEE_FLEXION_DEG: [f64; 50] = [
    3.97, 7.00, 10.52, 14.12, 17.38, 19.84, 21.27, 21.67, 21.22, 20.20,
    18.86, 17.35, 15.73, 14.08, 12.50, 11.09, 9.91, 8.97, 8.28, 7.86,
    7.72, 7.94, 8.60, 9.76, 11.50, 13.86, 16.97, 20.96, 26.00, 32.03,
    38.74, 45.60, 52.05, 57.54, 61.66, 64.12, 64.86, 63.95, 61.59, 57.97,
    53.27, 47.58, 40.94, 33.46, 25.38, 17.27, 9.94, 4.31, 1.12, 0.54,
];
