"""The five controllers of paper 001 through the Python API: presets, gains, bad input, stepping,
conditions and the simulation settings."""

from __future__ import annotations

import numpy as np
import pytest

import exoctl
from exoctl.controllers import ALL, BacksteppingSuperTwisting, CtSmc, CtSuperTwisting, Pid
from exoctl.data import paper001_table
from exoctl.studies.paper001_tuning import TABLE4_NAMES


@pytest.mark.parametrize("name", list(ALL))
def test_presets_carry_table4(name: str) -> None:
    table = paper001_table("table4")
    rows = table[table["controller"] == name]
    gains = ALL[name].paper().gains
    for _, row in rows.iterrows():
        np.testing.assert_array_equal(gains[TABLE4_NAMES[row["gain"]]], [row["hip"], row["knee"]])


@pytest.mark.parametrize("name", list(ALL))
def test_step_saturates_and_reset_restores(name: str, leg, gait) -> None:
    c = ALL[name].paper()
    r = gait.sample(0.0)
    ref = np.vstack([r["q"], r["qd"], r["qdd"], r["qddd"], r["qdddd"]])
    far = leg.state_on(r["q"] + [0.4, -0.4])
    u = c.step(0.0, far, ref)
    # 0.4 rad off asks for far more than 50 N m: the command sits on the limit, not below it.
    assert u.shape == (2,) and np.max(np.abs(u)) == 50.0, u
    fresh = ALL[name].paper().state
    near = leg.state_on(r["q"] + [1e-3, -1e-3])
    for k in range(1, 20):
        c.step(k * 1e-3, near, ref)
    # A law with internal states in use: stepping must have moved them. CT-SMC has no state of
    # its own, and with the analytic realisation its cascade slots (the filter's or
    # differentiator's states, docs/assumptions.md H) are unused.
    in_use = fresh.size and not (name == "ct_smc" and c.motor_reference.kind == "analytic")
    if in_use:
        assert not np.array_equal(c.state, fresh), c.state
    c.reset()
    np.testing.assert_array_equal(c.state, fresh)
    assert repr(c).startswith(type(c).__name__ + "(")


@pytest.mark.parametrize(
    ("factory", "name"),
    [
        (lambda: Pid(kp=-1.0, ki=0.0, kd=0.0), "kp"),
        (lambda: Pid(kp=1.0, ki=[1.0, np.nan], kd=0.0), "ki"),
        (lambda: CtSmc(phi=0.0), "phi"),
        (lambda: CtSmc(lambda_=[1.0, 2.0, 3.0]), "lambda_"),
        (lambda: CtSmc(kv_motor=-5.0), "kv_motor"),
        (lambda: CtSuperTwisting(k2=-1.0), "k2"),
        (lambda: CtSuperTwisting(feedforward="half"), "feedforward"),
        (lambda: CtSuperTwisting(sqrt_floor=0.0), "sqrt_floor"),
        (lambda: BacksteppingSuperTwisting(k1=np.inf), "k1"),
        (lambda: BacksteppingSuperTwisting(tau_max=-1.0), "tau_max"),
    ],
)
def test_bad_gains_are_rejected_by_name(factory, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        factory()


def test_conditions_change_the_plant_not_the_controller(leg, gait) -> None:
    heavy = exoctl.conditions.condition_named("nonideal").plant(leg)
    assert heavy.params["m1"] == pytest.approx(1.2 * leg.params["m1"])
    assert heavy.params["link_damping"] == (0.5, 0.5)
    ideal = exoctl.simulate(leg, CtSmc.paper(), gait, 0.2, dt=1e-4, continuous=True)
    nonideal = exoctl.simulate(
        leg, CtSmc.paper(), gait, 0.2, dt=1e-4, continuous=True, condition="nonideal"
    )
    assert nonideal.condition == "nonideal" and ideal.integrator == "ros2"
    assert np.max(np.abs(nonideal.error)) > 100 * np.max(np.abs(ideal.error))


def test_hardware_like_samples_at_21_hz_through_encoders(leg, gait) -> None:
    res = exoctl.simulate(
        leg, exoctl.controllers.PdGravity.paper(), gait, 1.0, dt=1 / 2100, condition="hardware_like"
    )
    assert res.control_samples == 22 and res.control_period == pytest.approx(1 / 21)
    two_rate = exoctl.simulate(
        leg, BacksteppingSuperTwisting.paper(), gait, 1.0, dt=1 / 2100, condition="hardware_like"
    )
    assert two_rate.inner_loop == "continuous" and two_rate.xc.shape == (2101, 2)
    assert "motor loop in continuous time" in two_rate.setting


def test_setting_errors_name_the_argument(leg, gait) -> None:
    with pytest.raises(ValueError, match="condition"):
        exoctl.simulate(leg, Pid.paper(), gait, 0.1, condition="lunar")
    with pytest.raises(ValueError, match="inner_loop"):
        exoctl.simulate(leg, Pid.paper(), gait, 0.1, inner_loop="continuous")
    with pytest.raises(ValueError, match="inner_loop"):
        exoctl.simulate(leg, CtSmc.paper(), gait, 0.1, inner_loop="fast")
    with pytest.raises(ValueError, match="condition"):
        exoctl.simulate(
            leg, Pid.paper(), gait, 0.1, dt=1 / 2100, continuous=True, condition="hardware_like"
        )
    with pytest.raises(ValueError, match="integrator"):
        exoctl.simulate(leg, Pid.paper(), gait, 0.1, integrator="euler")
    with pytest.raises(ValueError, match="control_period"):
        exoctl.simulate(leg, Pid.paper(), gait, 0.1, dt=1e-3, continuous=True, control_period=1e-3)


def test_continuous_cascades_track_far_better_than_table5(leg, gait) -> None:
    """The issue's measurement: simulated faithfully in continuous time the cascades track
    many orders of magnitude better than Table 5 (CT-SMC paper hip MSEp 2.1e-6)."""
    res = exoctl.simulate(leg, CtSmc.paper(), gait, 1.0, dt=1e-4, continuous=True)
    assert res.metrics().loc["hip", "mse_pos"] < 1e-12
    sampled = exoctl.simulate(leg, CtSmc.paper(), gait, 1.0, dt=1e-3)
    assert sampled.metrics().loc["hip", "mse_pos"] > 1e-4  # the 1 kHz motor loop fails


def test_published_instabilities(leg, gait) -> None:
    pid = exoctl.linearize(leg, Pid.paper(), gait)
    assert pid.max_real > 1.0 and abs(pid.dominant_frequency_hz - 17.0) < 1.0
    bs = exoctl.linearize(leg, BacksteppingSuperTwisting.paper(), gait)
    assert bs.jacobian.shape == (10, 10)
    assert np.min(bs.eigenvalues.real) < -1e5  # the stiff inner loop


def test_sampled_linearisation_shows_why_a_1khz_motor_loop_fails(leg, gait) -> None:
    """The issue's measurement: a motor loop sampled at 1 kHz diverges (Kv T / J >> 2)."""
    for cls in (CtSmc, BacksteppingSuperTwisting):
        sampled = exoctl.linearize(leg, cls.paper(), gait, t=1.0, control_period=1e-3)
        assert sampled.spectral_radius > 100 and not sampled.stable
    continuous = exoctl.linearize(leg, BacksteppingSuperTwisting.paper(), gait, t=1.0)
    assert continuous.stable and continuous.period is None
    # A slow, well-damped law sampled fast is as stable as its continuous loop.
    gentle = exoctl.controllers.PdGravity(kp=[50.0, 5.0], kd=[0.3, 0.0], motor_damping=0.05)
    assert exoctl.linearize(leg, gentle, gait).stable
    assert exoctl.linearize(leg, gentle, gait, control_period=1e-3, dt=1e-4).spectral_radius < 1


def test_a_bad_lambda_is_named_as_the_keyword_the_caller_passed() -> None:
    # The core's gain is "lambda", a Python keyword: the bindings take and name "lambda_".
    for cls in (CtSmc, BacksteppingSuperTwisting):
        with pytest.raises(ValueError, match="^lambda_: must not be negative"):
            cls(lambda_=[-1.0, 1.0])
