"""Joint-space bases (tailmorph.model.basis): shapes, nesting, the lumped selection and the modal normalisation."""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.model.basis import ChainModel, equal_count_groups, joint_positions
from tailmorph.model.config import DesignError

RNG = np.random.default_rng(7)


def _lengths(n):
    return RNG.uniform(0.5, 2.0, n) * 1.5 / n


def test_identity_is_the_full_model():
    L = _lengths(5)
    assert np.array_equal(ChainModel().tail_matrix(L), np.eye(10))
    assert ChainModel().coordinate_matrix(L).shape == (13, 13)


def test_pitch_and_yaw_share_the_plane_functions_in_urdf_order():
    L = _lengths(6)
    chain = ChainModel("smooth", 3)
    phi, Phi = chain.plane_matrix(L), chain.tail_matrix(L)
    assert Phi.shape == (12, 6)
    assert np.allclose(Phi[0::2, 0::2], phi) and np.allclose(Phi[1::2, 1::2], phi)
    assert np.all(Phi[0::2, 1::2] == 0) and np.all(Phi[1::2, 0::2] == 0)


def test_lumped_selects_the_first_joint_of_equal_count_groups():
    groups = equal_count_groups(12, 3)
    assert groups == [[1, 2, 3, 4], [5, 6, 7, 8], [9, 10, 11, 12]]
    assert [len(g) for g in equal_count_groups(10, 4)] == [3, 3, 2, 2]
    phi = ChainModel("lumped", 3).plane_matrix(np.full(12, 0.125))
    assert phi.sum() == 3 and [int(np.argmax(phi[:, j])) for j in range(3)] == [0, 4, 8]


def test_smooth_modes_are_nested_and_span_the_joint_space_at_m_equals_n():
    L = _lengths(8)
    for m in range(1, 8):
        small, big = ChainModel("smooth", m).plane_matrix(L), ChainModel("smooth", m + 1).plane_matrix(L)
        residual = big @ np.linalg.lstsq(big, small, rcond=None)[0] - small  # span(small) ⊂ span(big)
        assert np.abs(residual).max() < 1e-12
    assert np.linalg.matrix_rank(ChainModel("smooth", 8).plane_matrix(L)) == 8


def test_the_constant_mode_is_the_total_bend_spread_by_bone_length():
    L = _lengths(20)
    phi = ChainModel("smooth", 3).plane_matrix(L)
    assert phi[:, 0].sum() == pytest.approx(1.0)  # c_0 = total bend, rad
    assert np.allclose(phi[:, 0], L / L.sum())
    s = joint_positions(L)
    assert s[0] == 0 and np.all(np.diff(s) > 0) and s[-1] < 1
    # the same coefficients give nearly the same backbone shape at other n: total bend of mode 1 (linear)
    # is the length-weighted mean of 2s - 1, close to 0 for any uniform tail
    for n in (10, 30):
        assert abs(ChainModel("smooth", 2).plane_matrix(np.full(n, 1.5 / n))[:, 1].sum()) < 1.5 / n


def test_projection_recovers_basis_coordinates():
    L = _lengths(10)
    chain = ChainModel("smooth", 4)
    c = RNG.normal(size=(5, 8))
    q = c @ chain.tail_matrix(L).T
    assert np.allclose(chain.project(q, L), c)


@pytest.mark.parametrize("kwargs, match", [
    ({"basis": "spline"}, "basis must be one of"),
    ({"basis": "smooth"}, "needs modes"),
    ({"basis": "lumped", "modes": 0}, "needs modes"),
    ({"modes": 3}, "identity basis has one mode per joint"),
    ({"actuation": "tendons"}, "actuation must be one of"),
])
def test_bad_chain_settings_name_the_setting(kwargs, match):
    with pytest.raises(DesignError, match=match):
        ChainModel(**kwargs)
    with pytest.raises(DesignError, match="more than the tail's 3 links"):
        ChainModel("smooth", 4).plane_matrix(np.ones(3))
