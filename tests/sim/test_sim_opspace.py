"""The three controller parts on their own: osslow's Lambda, velos's filter, osppos's clamp."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.sim.dynamics import MujocoDynamics
from nudge.sim.model import HOME_Q, torque_limits
from nudge.sim.opspace import OscTarget, OsPPos, OsSlow, Velos


def test_lambda_is_the_exact_inverse_away_from_singularities(arm):
    m, _ = arm
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    exact = np.linalg.inv(slow.jac @ np.linalg.solve(slow.mass, slow.jac.T))
    assert np.abs(slow.lam - exact).max() < 0.01 * np.abs(exact).max()
    assert np.allclose(slow.jt_lam, slow.jac.T @ slow.lam)
    assert np.allclose(slow.lam, slow.lam.T)


def test_lambda_stays_bounded_at_the_wrist_singularity(arm):
    m, _ = arm
    slow = OsSlow(MujocoDynamics(m), damping=1e-3)
    q = HOME_Q.copy()
    q[4] = 0.0  # joints 4 and 6 aligned: J loses rank
    slow.update(q)
    assert np.all(np.isfinite(slow.lam))
    assert np.linalg.eigvalsh(slow.lam).max() <= 1.0 / (2 * 1e-3) + 1e-9


def test_velos_filter_primes_then_lags_a_step():
    velos = Velos(cutoff_hz=100.0, dt=0.001)
    jac = np.eye(6)
    assert np.allclose(velos.update(np.ones(6), jac), 1.0)  # first sample primes the filter
    out = velos.update(np.full(6, 2.0), jac)
    assert 1.0 < out[0] < 2.0  # a step in the input shows up gradually
    for _ in range(100):
        out = velos.update(np.full(6, 2.0), jac)
    assert np.allclose(out, 2.0, atol=1e-6)


def test_osppos_clamps_torques_to_the_motor_limits(arm):
    m, _ = arm
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    limits = torque_limits(m)
    servo = OsPPos(limits, kp=1600.0, kv=80.0)
    target = OscTarget(pos=np.zeros(3))
    pos = np.array([0.5, 0.0, 0.65])  # 0.82 m from the target: a huge command
    tau = servo.update(pos, target.rot.copy(), np.zeros(6), target, slow)
    assert servo.saturated
    assert np.all(tau <= limits[:, 1]) and np.all(tau >= limits[:, 0])
    assert np.any(np.isclose(np.abs(tau), limits[:, 1]))


def test_osppos_at_the_target_commands_gravity_only(arm):
    m, _ = arm
    slow = OsSlow(MujocoDynamics(m))
    slow.update(HOME_Q)
    servo = OsPPos(torque_limits(m))
    target = OscTarget(pos=np.array([0.5, 0.0, 0.65]))
    tau = servo.update(target.pos.copy(), target.rot.copy(), np.zeros(6), target, slow)
    assert not servo.saturated
    assert tau == pytest.approx(slow.grav, abs=1e-9)


class _WithoutFactor:
    """MujocoDynamics seen through the bare `Dynamics` protocol: no `solve_mass`."""

    def __init__(self, m):
        self._inner = MujocoDynamics(m)
        self.nv = self._inner.nv

    def compute(self, q, jac, mass, grav):
        self._inner.compute(q, jac, mass, grav)


def test_osslow_by_mujocos_factor_agrees_with_numpys_solve(arm):
    m, _ = arm
    rng = np.random.default_rng(3)
    fast, plain = OsSlow(MujocoDynamics(m)), OsSlow(_WithoutFactor(m))
    for _ in range(10):
        q = HOME_Q + rng.uniform(-0.5, 0.5, 6)
        fast.update(q)
        plain.update(q)
        for name in ("lam", "jt_lam", "jinv"):
            a, b = getattr(fast, name), getattr(plain, name)
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())


def test_velos_hands_out_a_new_array_each_sample():
    """velos publishes the twist as it is: the filter must never write to it again."""
    velos = Velos(cutoff_hz=100.0, dt=0.001)
    first = velos.update(np.ones(6), np.eye(6))
    kept = first.copy()
    second = velos.update(np.full(6, 2.0), np.eye(6))
    assert second is not first and not np.shares_memory(first, second)
    np.testing.assert_array_equal(first, kept)
