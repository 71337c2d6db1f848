"""Configuration dataclasses (tailmorph.model.config): docs/model.md §2 defaults and validation.

Every invalid design must raise DesignError at construction with a message
naming the offending parameter.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tailmorph.model import BodyPlan, DesignError, Limits, TailDesign
from tailmorph.model.config import LENGTH_SUM_RTOL


def test_defaults_are_table_1():
    # docs/model.md §2 table, and §4 for R = 500 N·m/s, E = 50 (N·m)², l_min = 0.2 m.
    b = BodyPlan()
    assert (b.torso_mass, b.torso_box, b.tail_mass, b.tail_box) == (5.0, (0.3, 1.0, 0.3), 1.5, (0.1, 1.5, 0.1))
    assert b.total_mass == 6.5 and b.tail_length == 1.5 and b.tail_density == pytest.approx(1.0)
    np.testing.assert_array_equal(b.attachment, [0.0, -0.5, 0.0])  # centre of the rear face
    lim = Limits()
    assert lim.joint_range == pytest.approx(math.pi / 3)
    assert lim.joint_velocity == pytest.approx(2 * math.pi)
    assert (lim.torque, lim.torque_rate, lim.total_effort) == (5.0, 500.0, 50.0)
    assert lim.total_effort == 2 * lim.torque**2  # one 2-DOF link at full torque
    assert lim.torso_range == pytest.approx(math.pi) and lim.torso_velocity == pytest.approx(2 * math.pi)
    assert lim.min_link_length == 0.2


@pytest.mark.parametrize("n", [1, 2, 3, 6, 30])
def test_uniform_design(n):
    d = TailDesign.uniform(n)
    assert d.n_links == n and d.nq == 3 + 2 * n and d.is_uniform
    assert d.lengths == pytest.approx((1.5 / n,) * n)
    assert sum(d.link_masses) == pytest.approx(1.5)


def test_masses_follow_lengths():
    d = TailDesign(lengths=(0.2, 0.5, 0.8))
    assert d.link_masses == pytest.approx((0.2, 0.5, 0.8))  # 1.5 kg / 1.5 m = 1 kg/m
    assert not d.is_uniform
    heavy = TailDesign(lengths=(0.2, 0.5, 0.8), body=BodyPlan(tail_mass=3.0))
    assert heavy.link_masses == pytest.approx((0.4, 1.0, 1.6))


def test_from_proportions_scales_to_tail_length():
    d = TailDesign.from_proportions([1, 2, 3])
    assert d.lengths == pytest.approx((0.25, 0.5, 0.75))
    short = BodyPlan().with_tail_length(1.2)
    assert sum(TailDesign.from_proportions([1, 1, 2], body=short).lengths) == pytest.approx(1.2)


def test_frozen():
    d = TailDesign.uniform(2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.lengths = (1.0, 0.5)  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        BodyPlan().torso_mass = 1.0  # type: ignore[misc]


def test_length_sum_tolerance_is_as_documented():
    ok = 1.5 * (1 + 0.5 * LENGTH_SUM_RTOL)
    assert sum(TailDesign(lengths=(0.5, 0.5, ok - 1.0)).lengths) == pytest.approx(ok)
    with pytest.raises(DesignError, match="lengths"):
        TailDesign(lengths=(0.5, 0.5, 1.5 * (1 + 3 * LENGTH_SUM_RTOL) - 1.0))


def test_round_trip_dicts():
    body = BodyPlan(torso_mass=4.0, tail_attachment=(0.0, -0.4, 0.01))
    assert BodyPlan.from_dict(body.to_dict()) == body
    lim = Limits(torque=3.0)
    assert Limits.from_dict(lim.to_dict()) == lim
    d = TailDesign(lengths=(0.5, 1.0), body=body)
    assert d.to_dict()["lengths"] == [0.5, 1.0]


def test_summary_mentions_masses():
    s = TailDesign.uniform(3).summary()
    assert "3 link(s), nq = 9, nu = 6" in s and "total mass: 6.5 kg" in s


# --- invalid designs: DesignError naming the parameter --------------------------------------------

BAD = [
    # (constructor, regex that names the parameter)
    (lambda: TailDesign.uniform(0), r"n_links"),
    (lambda: TailDesign.uniform(-2), r"n_links"),
    (lambda: TailDesign.uniform(2.5), r"n_links"),
    (lambda: TailDesign.uniform(True), r"n_links"),
    (lambda: TailDesign(lengths=()), r"lengths.*n >= 1"),
    (lambda: TailDesign(lengths=(1.5, 0.0)), r"lengths\[1\].*> 0"),
    (lambda: TailDesign(lengths=(1.7, -0.2)), r"lengths\[1\].*> 0"),
    (lambda: TailDesign(lengths=(float("nan"), 1.5)), r"lengths\[0\].*finite"),
    (lambda: TailDesign(lengths=(float("inf"),)), r"lengths\[0\].*finite"),
    (lambda: TailDesign(lengths=(0.5, 0.5)), r"lengths sum to 1 m.*tail length"),
    (lambda: TailDesign(lengths=(1.0, 1.0)), r"lengths sum to 2 m.*tail length"),
    (lambda: TailDesign(lengths=("a", "b")), r"lengths"),
    (lambda: TailDesign.from_proportions([1.0, -1.0]), r"proportions\[1\]"),
    (lambda: TailDesign.from_proportions([]), r"proportions"),
    (lambda: TailDesign.from_proportions([1.0, float("nan")]), r"proportions\[1\]"),
    (lambda: BodyPlan(torso_mass=0), r"torso_mass.*> 0"),
    (lambda: BodyPlan(torso_mass=-5.0), r"torso_mass"),
    (lambda: BodyPlan(torso_mass=float("nan")), r"torso_mass.*finite"),
    (lambda: BodyPlan(tail_mass=0.0), r"tail_mass"),
    (lambda: BodyPlan(torso_box=(0.3, 1.0)), r"torso_box.*3 entries"),
    (lambda: BodyPlan(torso_box=(0.3, 0.0, 0.3)), r"torso_box\[Y\]"),
    (lambda: BodyPlan(tail_box=(0.1, 1.5, -0.1)), r"tail_box\[Z\]"),
    (lambda: BodyPlan(tail_box=(float("nan"), 1.5, 0.1)), r"tail_box\[X\]"),
    (lambda: BodyPlan(tail_attachment=(0.0, float("nan"), 0.0)), r"tail_attachment"),
    (lambda: BodyPlan(tail_attachment=(0.0, -0.5)), r"tail_attachment"),
    (lambda: BodyPlan.from_dict({"torso_mas": 5.0}), r"torso_mas"),
    (lambda: Limits(torque=0.0), r"torque"),
    (lambda: Limits(joint_range=-1.0), r"joint_range"),
    (lambda: Limits(total_effort=float("nan")), r"total_effort"),
    (lambda: Limits.from_dict({"torq": 1.0}), r"torq"),
]


@pytest.mark.parametrize("make, pattern", BAD, ids=[f"bad{i}-{p.split(chr(92))[0][:14]}" for i, (_, p) in enumerate(BAD)])
def test_bad_designs_raise_design_error_naming_parameter(make, pattern):
    with pytest.raises(DesignError, match=pattern):
        make()


def test_design_error_is_a_value_error():
    assert issubclass(DesignError, ValueError)
