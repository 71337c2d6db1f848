"""The optimum must not get worse as links are added (README, Campaigns: monotonicity repair), checked with real IPOPT.

A variable-length tail can take the uniform lengths, so best_variable(n) ≤
best_uniform(n) is a theorem (up to the solver tolerance). best_uniform(n + 1) ≤
best_uniform(n) is what the study expects but *not* a theorem: n + 1 equal links
cannot place their joints where n equal links have theirs, and holding a joint
still costs torque from the shared budget uᵀu ≤ E. It is checked here as an
empirical property on these targets (a regression check of the optimiser). Multi-start from the zero guess alone does not always
find the better optimum, so each larger problem also gets the ``continuation``
start (the smaller answer mapped onto the chain, ``tailmorph.trajopt.guesses``),
as the benchmark does.

Small grid so the whole module runs in well under 2 minutes on 2 cores:
dt = 0.02 s over 0.5 s (25 intervals), n = 1, 2, 3, first 2 default targets.

Tolerance: IPOPT ``tol`` is 1e-6 on the (×100 scaled) KKT error; the costs are
O(1e-2) rad²·s, so we allow 1e-4 relative + 1e-8 absolute.
"""

from __future__ import annotations

import numpy as np
import pytest

from tailmorph.trajopt.problem import Grid, default_problem
from tailmorph.trajopt.solve import solve

GRID = Grid(dt=0.02, duration=0.5)
LINKS = (1, 2, 3)
TARGETS = (0, 1)
RTOL, ATOL = 1e-4, 1e-8


def _warm(sol):
    return {"grid": {"q": sol.q, "v": sol.v, "a": sol.a, "u": sol.u}, "lengths": sol.lengths}


def _within(larger: float, smaller: float) -> bool:
    return larger <= smaller * (1 + RTOL) + ATOL


@pytest.fixture(scope="module")
def campaign():
    """{(n, variable, target): Solution} solved with zero + continuation starts."""
    out = {}
    for tid in TARGETS:
        prev = None
        for n in LINKS:
            uni = solve(default_problem(n, tid, grid=GRID, starts=("zero",)), warm_start=prev, validate_solution=False)
            assert uni.success, f"uniform n={n} target {tid}: {uni.status}"
            out[(n, False, tid)] = uni
            prev = _warm(uni)
            var = solve(
                default_problem(n, tid, variable_lengths=True, grid=GRID, starts=("zero",)),
                warm_start=_warm(uni),
                validate_solution=False,
            )
            assert var.success, f"variable n={n} target {tid}: {var.status}"
            out[(n, True, tid)] = var
    return out


@pytest.mark.parametrize("tid", TARGETS)
@pytest.mark.parametrize("n", LINKS[1:])
def test_more_uniform_links_never_worse(campaign, n, tid):
    big, small = campaign[(n, False, tid)].cost, campaign[(n - 1, False, tid)].cost
    assert _within(big, small), f"target {tid}: uniform n={n} cost {big:.8g} > n={n - 1} cost {small:.8g}"


@pytest.mark.parametrize("tid", TARGETS)
@pytest.mark.parametrize("n", LINKS)
def test_variable_lengths_never_worse_than_uniform(campaign, n, tid):
    var, uni = campaign[(n, True, tid)], campaign[(n, False, tid)]
    assert _within(var.cost, uni.cost), f"target {tid}, n={n}: variable {var.cost:.8g} > uniform {uni.cost:.8g}"
    assert np.isclose(var.lengths.sum(), var.problem.design.body.tail_length)


def test_continuation_start_is_recorded(campaign):
    """Which start won is recorded; continuation is among the starts of every larger problem."""
    for (n, variable, tid), sol in campaign.items():
        kinds = [s.kind for s in sol.starts]
        assert sol.best_start in kinds
        if n > LINKS[0] or variable:
            assert "continuation" in kinds
