"""sinew.Model: names, shapes and units against the model file and finite differences of the
lengths (moment arms are -dl/dq: central differences, h = 1e-6 rad, agree to ~1e-8 m)."""
import numpy as np
import pytest

import sinew


def test_names(model):
    assert model.name == "arm2_6m"
    assert model.coordinates == ["shoulder", "elbow"]
    assert model.muscles == ["shoulder_flexor", "shoulder_extensor", "elbow_flexor",
                             "elbow_extensor", "biarticular_flexor", "biarticular_extensor"]
    assert model.segments == ["thorax", "upper_arm", "forearm"]
    assert model.rotational == [True, True]
    assert model.default_q.shape == (2,)


def test_moment_arms_are_minus_length_derivatives(model):
    q = np.array([0.4, 1.1])
    arms = model.moment_arms(q)
    assert arms.shape == (6, 2)
    h = 1e-6
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fd = -(model.lengths(q + dq) - model.lengths(q - dq)) / (2 * h)
        np.testing.assert_allclose(arms[:, j], fd, atol=1e-8)
    # a flexor shortens as its joint flexes: positive arm, a few centimetres
    assert 0.01 < arms[2, 1] < 0.06 and arms[3, 1] < 0


def test_batches_of_poses(model):
    q = np.array([[0.1, 0.2], [0.5, 1.0], [1.0, 1.5]])
    lengths, arms = model.lengths(q), model.moment_arms(q)
    assert lengths.shape == (3, 6) and arms.shape == (3, 6, 2)
    np.testing.assert_array_equal(arms[1], model.moment_arms(q[1]))
    np.testing.assert_array_equal(lengths[2], model.lengths(q[2]))
    assert np.all((lengths > 0.05) & (lengths < 1.0))  # metres


def test_inverse_dynamics(model):
    q = np.array([[0.3, 0.8], [0.6, 1.2]])
    zero = np.zeros_like(q)
    tau = model.inverse_dynamics(q, zero, zero)
    assert tau.shape == (2, 2)
    np.testing.assert_array_equal(tau[0], model.inverse_dynamics(q[0], zero[0], zero[0]))
    # tau is linear in qdd with the mass matrix: tau(qdd) - tau(0) = M qdd, M symmetric positive
    M = np.column_stack([model.inverse_dynamics(q[0], zero[0], e) - tau[0] for e in np.eye(2)])
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # an external load enters linearly (-J^T F): twice the force, twice the change
    F = np.array([3.0, -20.0, 0.0])
    p = np.array([0.0, -0.25, 0.0])

    def loaded(scale):
        return model.inverse_dynamics(q[0], zero[0], zero[0],
                                      loads=[("forearm", scale * F, p, np.zeros(3))])

    change = loaded(1.0) - tau[0]
    assert np.all(np.abs(change) > 0.1)  # N·m: 20 N a quarter metre from the elbow
    np.testing.assert_allclose(loaded(2.0) - tau[0], 2 * change, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(loaded(0.0), tau[0])


def test_errors(model):
    with pytest.raises(sinew.InputError, match="no_such_model"):
        sinew.Model("no_such_model.yaml")
    with pytest.raises(sinew.InputError, match=r"q has shape \(3\), expected \(2,\) or \(n, 2\)"):
        model.moment_arms(np.zeros(3))
    with pytest.raises(sinew.InputError, match="same number of rows"):
        model.inverse_dynamics(np.zeros((2, 2)), np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(sinew.InputError, match="segment 'hand'"):
        model.inverse_dynamics(np.zeros(2), np.zeros(2), np.zeros(2),
                               loads=[("hand", np.zeros(3), np.zeros(3), np.zeros(3))])
    assert issubclass(sinew.InputError, ValueError)
