"""The SEA leg through the Python API: eq. (1)-(4), overrides, presets."""

from __future__ import annotations

import numpy as np
import pytest

import exoctl


def test_table2_defaults_and_overrides() -> None:
    leg = exoctl.SeaLeg()
    p = leg.params
    assert (p["m1"], p["m2"], p["l1"], p["k"]) == (1.509, 1.5, 0.364, (138.65, 138.65))
    heavier = exoctl.SeaLeg(**{**p, "m2": 3.0})
    assert heavier.params["m2"] == 3.0
    assert heavier.mass_matrix([0.0, 0.3])[1, 1] > leg.mass_matrix([0.0, 0.3])[1, 1]
    assert exoctl.SeaLeg(k=200.0).params["k"] == (200.0, 200.0)


def test_equations_match_the_paper_by_hand() -> None:
    leg = exoctl.SeaLeg()
    m1, m2, lc1, lc2, l1, i1, i2, g = 1.509, 1.5, 0.0983, 0.0229, 0.364, 0.1213, 0.0116, 9.81
    q = np.array([-1.1, -0.7])
    qd = np.array([0.4, -0.9])
    c2 = np.cos(q[1])
    m11 = i1 + i2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
    m12 = i2 + m2 * (lc2**2 + l1 * lc2 * c2)
    m22 = i2 + m2 * lc2**2
    np.testing.assert_allclose(leg.mass_matrix(q), [[m11, m12], [m12, m22]], rtol=1e-14)
    h = m2 * l1 * lc2 * np.sin(q[1])
    np.testing.assert_allclose(
        leg.coriolis_matrix(q, qd), [[-h * qd[1], -h * qd.sum()], [h * qd[0], 0.0]], rtol=1e-14
    )
    g2 = m2 * lc2 * g * np.cos(q.sum())
    np.testing.assert_allclose(
        leg.gravity(q), [(m1 * lc1 + m2 * l1) * g * np.cos(q[0]) + g2, g2], rtol=1e-14
    )


def test_derivative_is_equation_one() -> None:
    leg = exoctl.SeaLeg()
    x = np.array([-1.2, -0.3, 0.2, -0.5, -1.15, -0.32, 0.1, 0.3])
    tau = np.array([1.5, -0.4])
    q, qd, qm, qdm = x[0:2], x[2:4], x[4:6], x[6:8]
    k = 138.65
    qdd = np.linalg.solve(
        leg.mass_matrix(q), k * (qm - q) - leg.coriolis_matrix(q, qd) @ qd - leg.gravity(q)
    )
    qddm = (tau - 0.015 * qdm - k * (qm - q)) / 0.01
    np.testing.assert_allclose(leg.derivative(x, tau), np.r_[qd, qdd, qdm, qddm], rtol=1e-12)


def test_human_segments_add_mass_and_scale() -> None:
    exo = exoctl.SeaLeg()
    with_human = exoctl.SeaLeg.paper(human=True)
    heavier = exoctl.SeaLeg(human={"mass_scale": 1.2})
    q = [-1.3, -0.2]
    g0, g1, g2 = exo.gravity(q), with_human.gravity(q), heavier.gravity(q)
    assert abs(g1[0]) > 3 * abs(g0[0])
    assert abs(g2[0]) > abs(g1[0])
    assert with_human.params["human"]["thigh_mass"] == 8.13


def test_state_on_reference_is_at_rest_against_gravity(leg) -> None:
    x = leg.state_on([-1.3, -0.5])
    xd = leg.derivative(x, leg.spring_torque(x) * 0 + leg.spring_torque(x))
    np.testing.assert_allclose(xd[2:4], 0.0, atol=1e-12)


def test_gait_reference_derivatives_and_period(gait) -> None:
    assert gait.period == 6.2
    t = np.linspace(0, 6.2, 101)
    s = gait.sample(t)
    assert s["q"].shape == (101, 2)
    h = 1e-5
    num = (gait.sample(t + h)["q"] - gait.sample(t - h)["q"]) / (2 * h)
    np.testing.assert_allclose(s["qd"], num, atol=1e-8)
    one = gait.sample(1.0)
    assert one["q"].shape == (2,)
    # horizontal convention: thigh hangs below the horizontal, knee flexion negative
    assert np.all(s["q"][:, 0] < 0) and np.all(s["q"][:, 1] <= 0.05)


def test_user_fourier_series() -> None:
    ref = exoctl.GaitReference.fourier(2.0, [0.1, -0.2], [[0.3, 0.0]], [[0.0, 0.5]])
    s = ref.sample(0.5)  # w t = pi/2
    np.testing.assert_allclose(s["q"], [0.1, 0.3], atol=1e-12)
    np.testing.assert_allclose(s["qd"], [-0.3 * np.pi, 0.0], atol=1e-12)
    assert ref.harmonics == 1


def test_presets_match_the_tables() -> None:
    c = exoctl.controllers.PdGravity.paper()
    np.testing.assert_array_equal(c.kp, [209.4915, 8.9701])
    np.testing.assert_array_equal(c.kd, [0.8808, 0.0])
    assert "PdGravity" in repr(c)


def test_controller_step_is_eq_5(leg) -> None:
    c = exoctl.controllers.PdGravity(kp=[10.0, 2.0], kd=[0.5, 0.1], model=leg)
    x = leg.state_on([-1.2, -0.4], [0.1, -0.2])
    ref = np.array([[-1.1, -0.5], [0.3, 0.0]])
    e = ref[0] - x[0:2]
    ed = ref[1] - x[2:4]
    expected = np.array([10.0, 2.0]) * e + np.array([0.5, 0.1]) * ed + leg.gravity(x[0:2])
    np.testing.assert_allclose(c.step(0.0, x, ref), expected, rtol=1e-14)
    big = exoctl.controllers.PdGravity(kp=1e6, kd=0.0, tau_max=5.0)
    assert np.all(np.abs(big.step(0.0, x, ref)) <= 5.0)


def test_pickle_free_repr_and_dims(leg) -> None:
    assert leg.state_dim == 8 and leg.input_dim == 2
    assert "SeaLeg" in repr(leg)
    assert "GaitReference" in repr(exoctl.GaitReference())


#: Winter's normative gait (normal cadence), hip and knee flexion in degrees at 0, 10, ...,
#: 90 % of the cycle: rows of the published table (shared/data/winter_normal_gait_deg.csv),
#: copied here so that the reference is checked against the data, not against itself.
WINTER_EVERY_10_PERCENT = np.array(
    [
        [19.33, 3.97],
        [16.40, 19.84],
        [8.48, 18.86],
        [-0.13, 11.09],
        [-6.40, 7.72],
        [-10.61, 13.86],
        [-6.95, 38.74],
        [9.22, 64.12],
        [19.45, 53.27],
        [21.50, 17.27],
    ]
)


@pytest.mark.parametrize("convention", ["horizontal", "clinical"])
def test_conventions_are_the_same_gait(convention: str) -> None:
    """Both conventions map Winter's flexion angles (A1, A2): clinical unchanged, horizontal
    as ``q_e1 = hip - pi/2``, ``q_e2 = -knee``; the 6-harmonic fit is within 1.5 deg of the
    table at these phases (its RMS over the whole table is below 0.8 deg)."""
    ref = exoctl.GaitReference(convention=convention)
    t = ref.period * np.arange(10) / 10
    q = ref.sample(t)["q"]
    flexion = np.deg2rad(WINTER_EVERY_10_PERCENT)
    if convention == "horizontal":
        expected = np.column_stack([flexion[:, 0] - np.pi / 2, -flexion[:, 1]])
    else:
        expected = flexion
    np.testing.assert_allclose(q, expected, atol=np.deg2rad(1.5))
