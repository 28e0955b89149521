"""Python API of the parallel ankle (the maths is tested in C++: parallel_ankle_test)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import poise
import poise._bench
import poise._core
from poise.kinematics import kutzbach_grubler

core = poise if hasattr(poise, "ParallelAnkle") else pytest.importorskip("poise._core")
AnkleChain, AnkleGeometry, AnkleStatus, ParallelAnkle = (
    core.AnkleChain, core.AnkleGeometry, core.AnkleStatus, core.ParallelAnkle)

DEG = math.pi / 180.0


def make_geometry() -> "AnkleGeometry":
    """Same geometry as tests/cpp/kinematics/parallel_ankle_test.cpp (θ = 0 at q = 0)."""
    def chain(A, c):
        A, c = np.array(A, float), np.array(c, float)
        r, e1 = 0.05, np.array([-1.0, 0.0, 0.0])
        return AnkleChain(axis_point_shank=A, axis_dir_shank=[0.0, 1.0, 0.0], crank_zero_dir_shank=e1,
                          crank_radius=r, rod_length=float(np.linalg.norm(A + r * e1 - c)), ball_point_foot=c)
    return AnkleGeometry(chain_a=chain((0.0, 0.035, 0.30), (-0.05, 0.035, 0.0)),
                         chain_b=chain((0.02, -0.035, 0.25), (-0.05, -0.035, 0.0)))


@pytest.fixture
def ankle():
    return ParallelAnkle(make_geometry())


def test_round_trip_numpy(ankle):
    for q in ([0.0, 0.0], [0.3, -0.2], np.array([-0.6, 0.25]), (0.1, -0.65)):
        theta = ankle.inverse(q)
        assert isinstance(theta, np.ndarray) and theta.shape == (2,) and theta.dtype == np.float64
        np.testing.assert_allclose(ankle.forward(theta, q0=[0.0, 0.0]), q, atol=1e-9)
        np.testing.assert_allclose(ankle.forward(theta), q, atol=1e-9)  # warm start
        np.testing.assert_allclose(ankle.warm_start, q, atol=1e-9)
        assert np.max(np.abs(ankle.closure_residual(theta, q))) < 1e-12
    np.testing.assert_allclose(ankle.inverse([0.0, 0.0]), [0.0, 0.0], atol=1e-12)


def test_unreachable_raises_with_status_name(ankle):
    with pytest.raises(ValueError, match="outside_workspace"):
        ankle.inverse([1.5, -0.7])
    theta, status = ankle.try_inverse([1.5, -0.7])
    assert status == AnkleStatus.outside_workspace and np.all(np.isfinite(theta))
    with pytest.raises(ValueError, match="outside_workspace"):
        ankle.forward([1.2, -1.2], q0=[0.0, 0.0])
    q, status = ankle.try_forward([1.2, -1.2], q0=[0.1, 0.0])
    assert status not in (AnkleStatus.ok, AnkleStatus.out_of_range)
    np.testing.assert_array_equal(q, [0.1, 0.0])  # the guess, finite
    q, status = ankle.try_forward([math.nan, 0.0])
    assert status == AnkleStatus.outside_workspace and np.all(np.isfinite(q))


def test_out_of_range_returns_normally(ankle):
    theta, status = ankle.try_inverse([1.5, 0.0])  # reachable, beyond the ±40° roll limit
    assert status == AnkleStatus.out_of_range
    np.testing.assert_array_equal(ankle.inverse([1.5, 0.0]), theta)
    assert not ankle.in_ankle_range([1.5, 0.0]) and ankle.in_ankle_range([0.2, 0.1])
    theta, status = ankle.try_inverse([38 * DEG, -36 * DEG])  # in range, crank b beyond −70°
    assert status == AnkleStatus.out_of_range and not ankle.in_actuator_range(theta)
    assert ankle.try_inverse([0.2, 0.1])[1] == AnkleStatus.ok
    assert {s.name for s in AnkleStatus.__members__.values()} == {
        "ok", "outside_workspace", "near_singular", "out_of_range", "not_converged"}


def test_jacobian_shape_dtype_and_consistency(ankle):
    q = np.array([0.25, -0.3])
    theta = ankle.inverse(q)
    J = ankle.jacobian(theta, q)
    assert J.shape == (2, 2) and J.dtype == np.float64
    np.testing.assert_allclose(ankle.jacobian(theta), J, atol=1e-12)  # q from forward
    h = 1e-6
    J_fd = np.column_stack([(ankle.forward(theta + h * e, q0=q) - ankle.forward(theta - h * e, q0=q)) / (2 * h)
                            for e in np.eye(2)])
    np.testing.assert_allclose(J, J_fd, atol=1e-6)


def test_torque_maps(ankle):
    q = np.array([-0.2, 0.15])
    theta = ankle.inverse(q)
    tau_q = np.array([10.0, -25.0])
    tau_theta = ankle.actuator_torque(theta, tau_q, q=q)
    assert tau_theta.shape == (2,) and tau_theta.dtype == np.float64
    np.testing.assert_allclose(tau_theta, ankle.jacobian(theta, q).T @ tau_q, rtol=1e-12)
    np.testing.assert_allclose(ankle.ankle_torque(theta, tau_theta), tau_q, rtol=1e-12)
    np.testing.assert_allclose(ankle.ankle_torque(theta, ankle.actuator_torque(theta, tau_q)), tau_q, rtol=1e-9)


def test_points_and_rotation(ankle):
    q = np.array([0.3, -0.2])
    R = ParallelAnkle.foot_rotation(q)
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(ankle.ball_point(1, q), R @ [-0.05, -0.035, 0.0], atol=1e-15)
    np.testing.assert_allclose(ankle.crank_tip(0, 0.0), [-0.05, 0.035, 0.30], atol=1e-15)
    with pytest.raises(IndexError):
        ankle.crank_tip(2, 0.0)


def test_geometry_round_trip_and_validation():
    g = make_geometry()
    g.chain_a.rod_length = 0.31             # nested struct is a reference: edits stick
    assert g.chain_a.rod_length == 0.31
    g.chain_b.axis_point_shank = [0.02, -0.035, 0.26]
    np.testing.assert_array_equal(g.chain_b.axis_point_shank, [0.02, -0.035, 0.26])
    assert g.chain_b.axis_point_shank.shape == (3,)
    g.roll_min = -0.5
    assert g.roll_min == -0.5 and g.pitch_max == pytest.approx(20 * DEG)
    assert repr(g).startswith("AnkleGeometry(chain_a=AnkleChain(axis_point_shank=[0, 0.035, 0.3]")
    assert "roll_min=-0.5" in repr(g)

    g = make_geometry()
    g.chain_a.axis_dir_shank = [0.0, 3.0, 0.0]  # normalized by the constructor
    a = ParallelAnkle(g)
    np.testing.assert_allclose(a.geometry.chain_a.axis_dir_shank, [0.0, 1.0, 0.0])
    np.testing.assert_allclose(g.chain_a.axis_dir_shank, [0.0, 3.0, 0.0])  # the input is not modified

    g.chain_a.rod_length = -0.1
    with pytest.raises(ValueError, match=r"AnkleGeometry\.chain_a\.rod_length = -0\.1: expected > 0"):
        ParallelAnkle(g)


def test_bench_loop_runs():
    a = ParallelAnkle(make_geometry())
    t = poise._bench.time_ankle_both(a, ParallelAnkle(make_geometry()), 20, 10, 3)
    assert t.shape == (20,) and np.all(t > 0)
    np.testing.assert_array_equal(a.warm_start, [0.0, 0.0])  # the caller's ankle is not touched


def test_kutzbach_grubler_seed_numbers():
    # Seed 000 §2: d = 6, n = 6 links, p = 7 joints, v = 4, ξ = 0, "F = 2".
    # With n counted including the ground, that needs Σf = 10 ...
    required = 2 - 6 * (6 - 7 - 1) - 4
    assert required == 10
    assert kutzbach_grubler(6, 6, 7, [2, 1, 1, 1, 1, 2, 2], v=4) == 2  # any f_i summing to 10
    # ... but the joints of this mechanism (U ankle, 2 R cranks, 2 U rod tops,
    # 2 S rod bottoms) sum to 14: consistent only with v = 0 (see the docstring).
    seed_joints = [2, 1, 1, 2, 2, 3, 3]
    assert kutzbach_grubler(6, 6, 7, seed_joints, v=4) == 6
    assert kutzbach_grubler(6, 6, 7, seed_joints) == 2


def test_kutzbach_grubler_our_mechanism():
    # links: shank (ground), U-joint cross, foot, crank a, crank b, rod a, rod b
    # joints: ankle pitch R, ankle roll R, crank a R, crank b R, rod-top U ×2, rod-bottom S ×2
    assert kutzbach_grubler(6, 7, 8, [1, 1, 1, 1, 2, 2, 3, 3]) == 2
    # S–S rods instead: each rod spins idly about its axis (ξ = 2).
    assert kutzbach_grubler(6, 7, 8, [1, 1, 1, 1, 3, 3, 3, 3], xi=2) == 2
    # planar four-bar: F = 3(4 − 4 − 1) + 4 = 1
    assert kutzbach_grubler(3, 4, 4, [1, 1, 1, 1]) == 1
    with pytest.raises(ValueError, match="joint freedoms"):
        kutzbach_grubler(6, 7, 8, [1, 1])
