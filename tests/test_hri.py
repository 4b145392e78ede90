"""Paper 002 part 2 from Python: the sEMG processing (40)-(43) on signals with a known
envelope and against a plain NumPy/SciPy implementation, its bad-input errors, and the
interaction loop's API (defaults, determinism, batch)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import exoctl
from exoctl.hri import (
    DEFAULT_PARAMS,
    axis_metrics,
    emg_stiffness,
    process_emg,
    simulate_hri,
    simulate_hri_batch,
    synthesize_emg,
)

RATE = 1000.0


def _known_envelope(seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """8 channels of Gaussian noise times a(t): E|x| = a(t) sqrt(2/pi) on every channel."""
    t = np.arange(0.0, 20.0, 1.0 / RATE)
    a = 0.5 + 0.4 * np.sin(2 * np.pi * 0.2 * t)
    rng = np.random.default_rng(seed)
    emg = a[:, None] * rng.standard_normal((t.size, 8))
    return emg, a * np.sqrt(2.0 / np.pi)


def test_envelope_of_a_known_amplitude() -> None:
    emg, truth = _known_envelope()
    env = process_emg(emg, RATE)
    # The 0.1 s window and the 2.5 Hz filter delay a 0.2 Hz envelope by ~0.1-0.2 s: compare
    # against the truth shifted by the best lag, away from the start-up.
    lags = range(0, 400, 10)
    errs = [np.max(np.abs(env[2000 + lag :] - truth[2000 : truth.size - lag])) for lag in lags]
    best = int(np.argmin(errs))
    assert 50 <= list(lags)[best] <= 250
    # Regression bound (commit ce4b6ed): 5 % of the envelope's peak after the best lag.
    assert errs[best] < 0.05 * truth.max()


def test_processing_matches_numpy_scipy() -> None:
    emg, _ = _known_envelope(3)
    emg = emg[:5000]
    d = 100
    mu0 = np.mean(np.abs(emg), axis=1)  # (40)
    c = np.cumsum(mu0)
    mu = np.empty_like(mu0)  # (41), growing window until full
    mu[:d] = c[:d] / np.arange(1, d + 1)
    mu[d:] = (c[d:] - c[:-d]) / d
    b, a = signal.butter(2, 2.5, fs=RATE)
    ref, _ = signal.lfilter(b, a, mu, zi=signal.lfilter_zi(b, a) * mu[0])
    ours = process_emg(emg, RATE, window=0.1)
    np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-12)


def test_normalisation_and_stiffness_map() -> None:
    emg, truth = _known_envelope()
    mu_max = float(truth.max())
    mu_bar = process_emg(emg, RATE, mu_max=mu_max)
    assert mu_bar.min() >= 0.0 and mu_bar.max() <= 1.0
    k = emg_stiffness(mu_bar, varphi=3.0, k_min=200.0, k_max=600.0)
    e = np.exp(-3.0 * mu_bar)
    np.testing.assert_allclose(k, (1 - e) / (1 + e) * 400.0 + 200.0, rtol=1e-12)
    assert np.all(np.diff(emg_stiffness(np.linspace(0, 1, 11))) > 0)


def test_synthetic_emg_follows_the_cocontraction() -> None:
    c = np.r_[np.full(4000, 0.1), np.full(4000, 0.7)]
    emg = synthesize_emg(c, seed=4)
    assert emg.shape == (8000, 8)
    np.testing.assert_array_equal(emg, synthesize_emg(c, seed=4))
    assert not np.array_equal(emg, synthesize_emg(c, seed=5))
    env = process_emg(emg, RATE)
    ratio = env[6000:].mean() / env[2000:4000].mean()
    # (rest + c) ratio 0.75 / 0.15 = 5, slightly less with the additive sensor noise (the
    # lower end 4.5 is a regression bound, commit ce4b6ed).
    assert 4.5 < ratio < 5.05


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"emg": np.zeros((100, 7)), "rate": RATE}, "emg"),
        ({"emg": np.zeros(100), "rate": RATE}, "emg"),
        ({"emg": np.zeros((0, 8)), "rate": RATE}, "emg"),
        ({"emg": np.r_[np.zeros((5, 8)), np.full((1, 8), np.nan)], "rate": RATE}, "emg"),
        ({"emg": np.zeros((100, 8)), "rate": 0.0}, "rate"),
        ({"emg": np.zeros((100, 8)), "rate": -200.0}, "rate"),
        ({"emg": np.zeros((100, 8)), "rate": float("nan")}, "rate"),
        ({"emg": np.zeros((100, 8)), "rate": 4.0}, "cutoff"),
        ({"emg": np.zeros((100, 8)), "rate": RATE, "window": 0.0}, "window"),
        ({"emg": np.zeros((100, 8)), "rate": RATE, "mu_max": 0.0}, "mu_max"),
    ],
)
def test_bad_emg_input_names_the_argument(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name}:"):
        process_emg(**kwargs)


def test_nan_sample_position_is_reported() -> None:
    emg = np.ones((50, 8))
    emg[17, 3] = np.nan
    with pytest.raises(ValueError, match="sample 17"):
        process_emg(emg, RATE)


def test_default_params_are_the_cores() -> None:
    a = simulate_hri("C3", subject={"seed": 9}, duration=1.0)
    b = simulate_hri("C3", subject={"seed": 9}, duration=1.0, params=dict(DEFAULT_PARAMS))
    np.testing.assert_array_equal(a.x, b.x)
    c = simulate_hri("C3", subject={"seed": 9}, duration=1.0, params={"rho": 0.03})
    assert not np.array_equal(a.x, c.x)


def test_runs_are_seeded_and_batch_matches() -> None:
    runs = [{"strategy": s, "subject": {"seed": 5}, "duration": 1.0} for s in ("C1", "C2", "C3")]
    batch = simulate_hri_batch(runs)
    for r, b in zip(runs, batch, strict=True):
        one = exoctl.simulate_hri(r["strategy"], subject=r["subject"], duration=1.0)
        np.testing.assert_array_equal(one.force, b.force)
        assert b.strategy == r["strategy"]
    other = simulate_hri("C3", subject={"seed": 6}, duration=1.0)
    assert not np.array_equal(other.force, batch[2].force)


def test_bad_loop_arguments() -> None:
    with pytest.raises(ValueError, match="strategy"):
        simulate_hri("C4")
    with pytest.raises(ValueError, match="subject"):
        simulate_hri("C1", subject={"stiffness": 3.0})
    with pytest.raises(ValueError, match="params"):
        simulate_hri("C1", params={"b": 3.0})
    with pytest.raises(ValueError, match="dt"):
        simulate_hri("C1", dt=0.0)
    with pytest.raises(ValueError, match="b_max"):
        simulate_hri("C2", params={"c2_b_max": 1.0}, duration=0.1)


def test_effort_and_metrics_definitions() -> None:
    r = simulate_hri("C1", subject={"seed": 2}, duration=2.0)
    p = np.abs(np.sum(r.force * r.v, axis=1))
    assert r.effort() == pytest.approx(np.trapezoid(p, r.t), rel=1e-12)
    m = axis_metrics(r.force[:, 0])
    assert m["MaxE"] == pytest.approx(np.max(np.abs(r.force[:, 0])))
    assert m["SD"] == pytest.approx(np.std(r.force[:, 0], ddof=1))
    # C1 has no intention estimate and no stiffness.
    assert np.all(r.k_x == 0.0)
    np.testing.assert_array_equal(r.x_hat, np.repeat(r.x_hat[:1], len(r.t), axis=0))


def test_interaction_controller_steps_like_the_loop() -> None:
    """The device-loop object reproduces the simulated loop's torques sample by sample when
    fed the same measurements: the logged joint state and force, and the sEMG the loop drew
    (the same seeded synthesiser, at the co-contraction recovered from the logged K_h)."""
    ref = simulate_hri("C3", subject={"seed": 0}, duration=0.5)
    c = (ref.k_h / 300.0 - 1.0) / 2.0  # the nominal subject: k_h0 = 300, k_gain = 2
    emg = synthesize_emg(c, seed=0)
    ctl = exoctl.controllers.InteractionController("C3", seed=0)
    for k in range(len(ref.t)):
        tau = ctl.step(ref.t[k], ref.q[k], ref.qd[k], ref.force[k], emg[k])
        np.testing.assert_allclose(tau, ref.tau[k], rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(ctl.x_c, ref.x_c[-1], rtol=1e-12)
    assert ctl.stiffness == pytest.approx(ref.k_x[-1])
    with pytest.raises(ValueError, match="emg"):
        ctl.step(0.0, ref.q[0], np.zeros(4), ref.force[0], np.zeros(7))
    with pytest.raises(ValueError, match="force"):
        ctl.step(0.0, ref.q[0], np.zeros(4), [np.nan, 0.0], np.zeros(8))
