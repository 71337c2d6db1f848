"""Targets (docs/model.md §3) and the Hermite–Simpson building blocks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tailmorph.targets import (
    RATE_BOUND,
    TargetError,
    check_bounds,
    default_targets,
    generate_fourier_targets,
    load_targets_csv,
)
from tailmorph.transcription import hermite_simpson as hs


def test_default_set_is_100_targets_within_bounds_checked_densely():
    targets = default_targets()
    assert len(targets) == 100
    for tgt in targets:
        assert np.all(tgt.angles([0.0]) == pytest.approx(0.0, abs=1e-12))
        max_angle, max_rate = check_bounds(tgt, dense_points=20001)
        assert max_angle <= math.pi
        assert max_rate <= RATE_BOUND * (1 + 1e-9)


def test_shipped_set_is_what_the_seeded_generator_makes():
    shipped = default_targets(range(5))
    regenerated = generate_fourier_targets(count=5)
    t = np.linspace(0, 0.5, 101)
    for a, b in zip(shipped, regenerated):
        assert np.allclose(a.angles(t), b.angles(t), atol=1e-12)


def test_rates_are_the_derivative_of_angles():
    tgt = default_targets([7])[0]
    t = np.linspace(0.01, 0.49, 50)
    eps = 1e-6
    fd = (tgt.angles(t + eps) - tgt.angles(t - eps)) / (2 * eps)
    assert np.allclose(tgt.rates(t), fd, atol=1e-5)


def test_targets_are_rich_rotations_in_all_three_axes():
    peaks = np.array([np.abs(t.angles(np.linspace(0, 0.5, 501))).max(axis=0) for t in default_targets()])
    # Every axis moves by more than 20° in at least a quarter of the targets.
    assert np.all(np.percentile(peaks, 75, axis=0) > math.radians(20))


def _write(path, text):
    path.write_text(text)
    return path


def test_csv_target_in_degrees_is_resampled(tmp_path):
    t = np.linspace(0, 0.5, 51)
    deg = np.column_stack([30 * np.sin(np.pi * t), 10 * t, -20 * t**2])
    rows = "\n".join(f"{a},{b},{c},{d}" for a, (b, c, d) in zip(t, deg))
    p = _write(tmp_path / "m.csv", "# units: deg\nt,roll,pitch,yaw\n" + rows)
    tgt = load_targets_csv(p)
    assert tgt.duration == pytest.approx(0.5)
    assert np.allclose(tgt.angles(t), np.radians(deg), atol=1e-9)
    # Column-name units work too.
    p2 = _write(tmp_path / "m2.csv", "t,roll_deg,pitch_deg,yaw_deg\n" + rows)
    assert np.allclose(load_targets_csv(p2).angles(t), np.radians(deg), atol=1e-9)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("t,roll,pitch\n0,0,0\n0.5,1,1\n", "missing column"),
        ("t,roll,pitch,yaw\n0,0,0,0\n0.3,1,1,1\n0.2,1,1,1\n0.5,0,0,0\n", "increase strictly"),
        ("t,roll,pitch,yaw\n0,0,0,0\n0.4,1,1,1\n", "from 0 to 0.5"),
        ("t,roll,pitch,yaw\n0,0,0,0\n0.25,4,0,0\n0.5,0,0,0\n", "exceeds 180"),
        ("t,roll,pitch,yaw\n0,0,0,0\n0.25,x,0,0\n0.5,0,0,0\n", "row 3"),
        ("t,roll,pitch,yaw\n0,0.1,0,0\n0.5,0,0,0\n", "start at zero"),
        ("t,roll,pitch,yaw\n0,0,0,0\n0.25,3,0,0\n0.5,0,0,0\n", "°/s"),
    ],
)
def test_csv_target_errors_name_the_problem(tmp_path, text, fragment):
    p = _write(tmp_path / "bad.csv", "# units: rad\n" + text)
    with pytest.raises(TargetError) as err:
        load_targets_csv(p)
    assert fragment in str(err.value) and "bad.csv" in str(err.value)


def test_csv_without_units_is_refused(tmp_path):
    p = _write(tmp_path / "nounits.csv", "t,roll,pitch,yaw\n0,0,0,0\n0.5,0,0,0\n")
    with pytest.raises(TargetError, match="units"):
        load_targets_csv(p)


def test_simpson_weights_integrate_cubics_exactly():
    n_int, h = 7, 0.1
    t = np.linspace(0, n_int * h, 2 * n_int + 1)
    w = hs.quadrature_weights(n_int, h)
    f = 3 * t**3 - t**2 + 2
    T = n_int * h
    exact = 3 * T**4 / 4 - T**3 / 3 + 2 * T  # ∫0^T (3t³ − t² + 2) dt
    assert w @ f == pytest.approx(exact, rel=1e-12)


def test_interpolants_reproduce_their_polynomial_class():
    n_int, T = 5, 0.5
    t = np.linspace(0, T, 2 * n_int + 1)
    dense = np.linspace(0, T, 97)
    quad = lambda s: 2 * s**2 - s + 0.3  # noqa: E731
    assert np.allclose(hs.interpolate_control(t, quad(t)[:, None], dense)[:, 0], quad(dense))
    cubic = lambda s: s**3 - 2 * s + 1  # noqa: E731
    dcubic = lambda s: 3 * s**2 - 2  # noqa: E731
    x = hs.interpolate_state(t, cubic(t)[:, None], dcubic(t)[:, None], dense)[:, 0]
    assert np.allclose(x, cubic(dense))


def test_defects_vanish_for_an_exact_cubic():
    # x(t) = t³ on one interval [0, h]: f = 3t², so Hermite–Simpson is exact.
    h = 0.3
    x = lambda s: s**3  # noqa: E731
    f = lambda s: 3 * s**2  # noqa: E731
    mid, simpson = hs.defects(x(0), x(h / 2), x(h), f(0), f(h / 2), f(h), h)
    assert abs(mid) < 1e-15 and abs(simpson) < 1e-15


def test_grid_must_divide_duration():
    with pytest.raises(ValueError, match="whole number"):
        hs.n_intervals(0.5, 0.003)
