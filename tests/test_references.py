"""Splines and recorded trajectories (:mod:`exoctl.references`): the core's evaluation
against scipy's, exact polynomials, continuity, extrapolation, recorded data of a known
sine, every refusal naming its argument, and runs of papers 001 and 002 on a spline through
their own references."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import interpolate

import exoctl
from exoctl import references
from exoctl.controllers import CtSmc, PdGravity, m1, m3
from exoctl.references import PiecewiseReference

NAMES = ("q", "qd", "qdd", "qddd", "qdddd")
RNG_SEED = 20261218


def _ppoly(r: PiecewiseReference) -> interpolate.PPoly:
    """scipy's PPoly on the reference's own breakpoints and coefficients."""
    return interpolate.PPoly(np.moveaxis(r.coefficients[:, ::-1, :], 1, 0), r.breakpoints)


def _clamped(degree: int, joints: int) -> tuple[list, list]:
    ends = [(m, np.zeros(joints)) for m in range(1, (degree - 1) // 2 + 1)]
    return ends, ends


@pytest.mark.parametrize("degree", [3, 5, 7])
@pytest.mark.parametrize("joints", [1, 4, 7])
def test_the_core_spline_equals_scipys_values_and_derivatives(degree: int, joints: int) -> None:
    rng = np.random.default_rng(RNG_SEED + degree + 10 * joints)
    t = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 3.0, 13)), [3.0]])
    y = rng.normal(size=(t.size, joints))
    r = references.spline(t, y, degree=degree)
    assert (r.joints, r.degree, r.t_range, r.extrapolate) == (joints, degree, (0.0, 3.0), "hold")
    bspline = interpolate.make_interp_spline(t, y, k=degree, bc_type=_clamped(degree, joints))
    pp = _ppoly(r)
    ts = rng.uniform(0.0, 3.0, 2000)
    s = r.sample(ts)
    for k, name in enumerate(NAMES):
        for oracle in (pp(ts, nu=k), bspline(ts, nu=k)):
            # Relative to the derivative's own scale (measured: at most 1.5e-14, degree 7).
            scale = 1.0 + np.max(np.abs(oracle))
            assert np.max(np.abs(s[name] - oracle)) <= 1e-12 * scale, (degree, name)
    # A scalar time gives one row.
    one = r.sample(1.2345)
    assert one["qdd"].shape == (joints,)
    np.testing.assert_array_equal(one["qdd"], r.sample([1.2345])["qdd"][0])


def test_a_known_polynomial_is_reproduced_exactly() -> None:
    # On [0.5, 2.5]: q = 0.25 - s + 0.5 s^2 + 0.125 s^3, s = t - 0.5 (dyadic: exact in f64).
    c = np.array([[0.25, -1.0, 0.5, 0.125]]).reshape(1, 4, 1)
    r = PiecewiseReference([0.5, 2.5], c)
    s = np.arange(0.0, 2.0 + 1e-12, 0.125)
    out = r.sample(s + 0.5)
    np.testing.assert_array_equal(out["q"][:, 0], 0.25 - s + 0.5 * s**2 + 0.125 * s**3)
    np.testing.assert_array_equal(out["qd"][:, 0], -1.0 + s + 0.375 * s**2)
    np.testing.assert_array_equal(out["qdd"][:, 0], 1.0 + 0.75 * s)
    np.testing.assert_array_equal(out["qddd"][:, 0], np.full(s.size, 0.75))
    np.testing.assert_array_equal(out["qdddd"][:, 0], np.zeros(s.size))
    # A not-a-knot quintic through samples of a quintic is that quintic.
    t = np.linspace(-1.0, 2.0, 9)
    coeffs = np.array([0.3, -1.2, 0.7, 0.05, -0.4, 0.11])
    poly = np.polynomial.Polynomial(coeffs)
    fit = references.recorded(t, poly(t))
    ts = np.linspace(-1.0, 2.0, 301)
    got = fit.sample(ts)
    for k, name in enumerate(NAMES):
        truth = poly.deriv(k)(ts) if k else poly(ts)
        np.testing.assert_allclose(got[name][:, 0], truth, rtol=0, atol=1e-10)


def _piece_values(c: np.ndarray, h: float) -> np.ndarray:
    """Derivatives 0..4 of one interval's polynomial (powers ascending) at s = h."""
    p = np.polynomial.Polynomial(c)
    return np.array([p.deriv(k)(h) if k else p(h) for k in range(5)])


def test_quintic_is_c4_and_clamped_the_cubics_jerk_jumps() -> None:
    rng = np.random.default_rng(RNG_SEED)
    t = np.linspace(0.0, 2.0, 9)
    y = rng.normal(size=(9, 2))
    for degree, smooth_up_to in ((5, 4), (3, 2)):
        r = references.spline(t, y, degree=degree)
        b, c = r.breakpoints, r.coefficients
        jumps = np.zeros(5)
        for i in range(1, b.size - 1):
            for j in range(2):
                left = _piece_values(c[i - 1, :, j], b[i] - b[i - 1])
                right = _piece_values(c[i, :, j], 0.0)
                jumps = np.maximum(jumps, np.abs(left - right) / (1.0 + np.abs(right)))
        assert np.all(jumps[: smooth_up_to + 1] < 1e-9), (degree, jumps)
        if degree == 3:
            assert jumps[3] > 1e-3  # the cubic's jerk steps at the waypoints (documented)
        ends = r.sample([0.0, 2.0])
        for name in NAMES[1 : (degree - 1) // 2 + 1]:
            np.testing.assert_allclose(ends[name], 0.0, atol=1e-9)
        np.testing.assert_allclose(ends["q"], y[[0, -1]], atol=1e-12)


def test_hold_and_periodic_extrapolation() -> None:
    t = np.linspace(0.0, 1.0, 6)
    y = np.sin(2 * np.pi * t)[:, None] + 0.5
    y[-1] = y[0]
    held = references.spline(t, y)
    before, after = held.sample(-3.0), held.sample(7.5)
    np.testing.assert_allclose(before["q"], [y[0, 0]], atol=1e-12)
    np.testing.assert_allclose(after["q"], [y[-1, 0]], atol=1e-12)
    for name in NAMES[1:]:
        assert before[name][0] == 0.0 and after[name][0] == 0.0
    cyclic = references.spline(t, y, bc="periodic")
    assert cyclic.extrapolate == "periodic" and cyclic.period == 1.0
    ts = np.linspace(0.05, 0.95, 7)
    inside = cyclic.sample(ts)
    for shift in (-2.0, 1.0, 5.0):
        out = cyclic.sample(ts + shift)
        for name in NAMES:
            np.testing.assert_allclose(out[name], inside[name], atol=1e-9)


def test_recorded_sine_recovers_q_qd_qdd() -> None:
    # 0.5 Hz sine sampled at 200 Hz for 4 s; quintic not-a-knot interpolation, checked on a
    # fine grid over the whole record (ends included). Measured: max errors 6.7e-15 (q),
    # 9.1e-12 (qd), 8.2e-9 (qdd) rad(/s, /s^2); bounds a decade or more above.
    w = np.pi
    t = np.linspace(0.0, 4.0, 801)
    r = references.recorded(t, np.sin(w * t))
    ts = np.linspace(0.0, 4.0, 10001)
    s = r.sample(ts)
    assert np.max(np.abs(s["q"][:, 0] - np.sin(w * ts))) < 1e-12
    assert np.max(np.abs(s["qd"][:, 0] - w * np.cos(w * ts))) < 1e-10
    assert np.max(np.abs(s["qdd"][:, 0] + w * w * np.sin(w * ts))) < 1e-7


def test_recorded_noisy_sine_with_smoothing_beats_interpolation() -> None:
    # The same sine with 1 mrad of measurement noise: interpolating every sample carries the
    # noise into qd, a GCV smoothing spline does not. Checked on the middle 3 s.
    rng = np.random.default_rng(RNG_SEED)
    w = np.pi
    t = np.linspace(0.0, 4.0, 801)
    q = np.sin(w * t) + 1e-3 * rng.normal(size=t.size)
    ts = np.linspace(0.5, 3.5, 3001)
    truth = w * np.cos(w * ts)
    raw = references.recorded(t, q, degree=3).sample(ts)["qd"][:, 0]
    smooth = references.recorded(t, q, smoothing="auto")
    assert smooth.degree == 3
    smoothed = smooth.sample(ts)["qd"][:, 0]
    err_raw, err_smooth = np.max(np.abs(raw - truth)), np.max(np.abs(smoothed - truth))
    assert err_smooth < 0.05 < err_raw, (err_raw, err_smooth)
    fixed = references.recorded(t, q, degree=3, smoothing=1e-4)
    assert np.max(np.abs(fixed.sample(ts)["q"][:, 0] - np.sin(w * ts))) < 5e-3


def test_refusals_name_the_argument() -> None:
    t = np.linspace(0.0, 1.0, 8)
    y = np.zeros((8, 2))
    bad_t = t.copy()
    bad_t[3], bad_t[4] = bad_t[4], bad_t[3]
    nan_y = y.copy()
    nan_y[2, 1] = np.nan
    pr, z = PiecewiseReference, np.zeros
    cases = [
        (lambda: references.spline(bad_t, y), "times", ValueError),
        (lambda: references.spline(t, nan_y), "waypoints", ValueError),
        (lambda: references.spline(t, np.zeros((7, 2))), "waypoints", ValueError),
        (lambda: references.spline(t, np.zeros((8, 0))), "waypoints", ValueError),
        (lambda: references.spline(t, np.zeros((8, 8))), "waypoints", ValueError),
        (lambda: references.spline(t, np.zeros((8, 2, 1))), "waypoints", ValueError),
        (lambda: references.spline(t, y, degree=4), "degree", ValueError),
        (lambda: references.spline(t, y, degree=9), "degree", ValueError),
        (lambda: references.spline(t, y, degree=2.5), "degree", TypeError),
        (lambda: references.spline(t, y, bc="free"), "bc", ValueError),
        (lambda: references.spline(t, np.c_[t, t], bc="periodic"), "waypoints", ValueError),
        (lambda: references.spline(t, y, extrapolate="mirror"), "extrapolate", ValueError),
        (lambda: references.spline([0.0, np.inf], [[0.0], [1.0]]), "times", ValueError),
        (lambda: references.spline("abc", y), "times", TypeError),
        (lambda: references.recorded(t, np.zeros(7)), "q", ValueError),
        (lambda: references.recorded(t[:3], np.zeros(3)), "t", ValueError),
        (lambda: references.recorded(t, y, smoothing="lots"), "smoothing", ValueError),
        (lambda: references.recorded(t, y, smoothing=-1.0), "smoothing", ValueError),
        (lambda: references.recorded(t, y, smoothing=1.0, degree=5), "degree", ValueError),
        (lambda: pr([0.0, 1.0], z((1, 2, 8))), "coefficients", ValueError),
        (lambda: pr([0.0, 1.0], z((1, 9, 1))), "coefficients", ValueError),
        (lambda: pr([0.0, 1.0, 2.0], z((1, 2, 1))), "breakpoints", ValueError),
        (lambda: pr([1.0, 0.0], z((1, 2, 1))), "breakpoints", ValueError),
        (lambda: pr([0.0, 1.0], np.full((1, 2, 1), np.nan)), "coefficients", ValueError),
        (lambda: pr([0.0, 1.0], z((1, 2))), "coefficients", TypeError),
        (lambda: pr([0.0, 1.0], z((1, 2, 1)), "x"), "extrapolate", ValueError),
    ]
    for call, name, kind in cases:
        with pytest.raises(kind, match=rf"^{name}\b"):
            call()
    r = references.spline(t, y)
    with pytest.raises(ValueError, match=r"^t\b"):
        r.sample([0.0, np.nan])


def test_too_many_samples_are_refused_before_fitting() -> None:
    before = exoctl.get_limits()["max_bytes"]
    try:
        exoctl.set_limits(max_bytes=100_000)
        t = np.linspace(0.0, 10.0, 5001)
        with pytest.raises(exoctl.TooLargeError, match=r"^t\b"):
            references.recorded(t, np.sin(t))
        with pytest.raises(exoctl.TooLargeError, match=r"^times\b"):
            references.spline(t, np.sin(t))
        # The core checks its own copies too (names its argument).
        with pytest.raises(exoctl.TooLargeError, match=r"^(breakpoints|coefficients)\b"):
            PiecewiseReference(t, np.zeros((5000, 4, 1)))
    finally:
        exoctl.set_limits(max_bytes=before)
    assert references.recorded(t, np.sin(t)).joints == 1


def _gait_spline(gait: exoctl.GaitReference, intervals: int) -> PiecewiseReference:
    tk = np.linspace(0.0, gait.period, intervals + 1)
    qk = gait.sample(tk)["q"]
    qk[-1] = qk[0]
    return references.spline(tk, qk, bc="periodic")


def test_a_paper001_run_on_a_spline_through_the_gait_equals_the_gait_run(leg, gait) -> None:
    # A periodic quintic through 200 points of one gait cycle: reference errors measured
    # 4.6e-11 rad (q), 1.0e-6 rad/s^2 (qdd). Over two cycles of PD+G (sampled, 1 kHz) the
    # states differ by at most 5.5e-8 (measured); under CT-SMC (continuous time, uses qdd)
    # over one cycle by 1.2e-7. Bounds: 1e-6.
    r = _gait_spline(gait, 200)
    a = exoctl.simulate(leg, PdGravity.paper(), gait, duration=2 * gait.period, dt=1e-3)
    b = exoctl.simulate(leg, PdGravity.paper(), r, duration=2 * gait.period, dt=1e-3)
    assert a.status == b.status == "completed"
    assert np.max(np.abs(a.x - b.x)) < 1e-6
    np.testing.assert_allclose(b.q_ref, a.q_ref, atol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", exoctl.RunStatusWarning)
        c = exoctl.simulate(leg, CtSmc.paper(), gait, duration=gait.period, continuous=True)
        d = exoctl.simulate(leg, CtSmc.paper(), r, duration=gait.period, continuous=True)
    assert c.status == d.status == "completed"
    assert np.max(np.abs(c.x - d.x)) < 1e-6
    # simulate_batch takes it too, with the same result.
    (e,) = exoctl.simulate_batch(
        [{"plant": leg, "controller": PdGravity.paper(), "reference": r, "duration": 1.0}]
    )
    f = exoctl.simulate(leg, PdGravity.paper(), r, duration=1.0)
    np.testing.assert_array_equal(e.x, f.x)


def test_paper001_refuses_a_reference_of_the_wrong_kind_or_size(leg) -> None:
    t = np.linspace(0.0, 1.0, 8)
    three = references.spline(t, np.zeros((8, 3)))
    with pytest.raises(ValueError, match=r"^reference\b"):
        exoctl.simulate(leg, PdGravity.paper(), three, duration=0.1)
    with pytest.raises(TypeError, match=r"^reference\b"):
        exoctl.simulate(leg, PdGravity.paper(), object(), duration=0.1)
    with pytest.raises(ValueError, match=r"reference"):
        exoctl.simulate_batch(
            [{"plant": leg, "controller": PdGravity.paper(), "reference": three, "duration": 0.1}]
        )


def _eq44_spline(intervals: int) -> PiecewiseReference:
    tk = np.linspace(0.0, 2 * np.pi, intervals + 1)
    offset, cos, sin = [0.0, 0.3, 0.0, 1.57], [0.3, 0.0, -0.3, 0.3], [0.1, 0.1, 0.1, 0.0]
    qk = np.asarray(offset) + np.outer(np.cos(tk), cos) + np.outer(np.sin(tk), sin)
    qk[-1] = qk[0]
    return references.spline(tk, qk, bc="periodic")


def test_a_paper002_run_on_a_spline_through_eq44_equals_the_eq44_run() -> None:
    # 200 intervals over eq. (44)'s 2 pi period. Measured over 10 s: joint angles differ by
    # 2.0e-14 rad (M1) and 9.6e-13 rad (M3); the desired angles by 2.0e-14 rad. Bound 1e-9.
    r = _eq44_spline(200)
    for law in (m1, m3):
        a = exoctl.simulate_arm(law(), duration=10.0)
        b = exoctl.simulate_arm(law(), duration=10.0, reference=r)
        assert a.status == b.status == "completed"
        assert np.max(np.abs(a.q - b.q)) < 1e-9, law.__name__
        np.testing.assert_allclose(b.q_ref, a.q_ref, atol=1e-9)
    with pytest.raises(ValueError, match=r"^reference\b"):
        exoctl.simulate_arm(
            m1(), duration=0.1, reference=references.spline([0, 1], [[0, 0], [1, 1]])
        )
