"""Target torso trajectories (docs/model.md §3).

A target is the torso orientation Θ(t) = (roll, pitch, yaw), rad, over
``[0, duration]``. Two kinds:

* :class:`FourierTarget` — each axis a fifth-degree Fourier series
  θ_i(t) = a_i0 + Σ_{j=1..5} (a_ij cos(j ω_i t) + b_ij sin(j ω_i t)), with
  θ_i(0) = 0, |θ_i| ≤ 180° and |θ̇_i| ≤ 360°/s over the whole duration.
* :class:`SampledTarget` — user data (e.g. a measured manoeuvre), resampled
  with a C² cubic spline.

The default set of 100 Fourier targets is generated once from a fixed seed by
:func:`generate_fourier_targets` and **shipped** as ``tailmorph/data/targets_default.json``;
:func:`default_targets` reads that file, so results do not change when code
changes. ``python -m tailmorph.targets`` regenerates it.

Generator (seeded, documented choices): per axis, fundamental ω ~ U(0.25, 1)·2π/T
(a quarter to one fundamental period in the window); coefficients
a_j, b_j ~ N(0, (1/j²)²) (decaying spectrum; over the shipped set the peak |angle| of a target has median 47°, max 120°); a_0 = −Σ a_j so θ(0) = 0; then the
series is scaled so that its peak rate is s·360°/s with s ~ U(0.4, 1.0),
and shrunk further if needed so that |θ| ≤ 180°. Bounds are verified on
``dense_points`` (default 5001) samples with the analytic derivative.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

AXES = ("roll", "pitch", "yaw")
HARMONICS = 5
DEFAULT_DURATION = 0.5
DEFAULT_SEED = 20240614
DEFAULT_COUNT = 100
ANGLE_BOUND = math.pi
RATE_BOUND = math.radians(360.0)


class TargetError(ValueError):
    """A target that cannot be used; the message names the file, row or column."""


@dataclass(frozen=True)
class FourierTarget:
    """Fifth-degree Fourier target.

    Attributes
    ----------
    target_id : int
        Index in its set.
    omega : (3,) tuple
        Fundamental angular frequency per axis (roll, pitch, yaw), rad/s.
    a : (3, 6) tuple of tuples
        Cosine coefficients a_i0 … a_i5, rad.
    b : (3, 5) tuple of tuples
        Sine coefficients b_i1 … b_i5, rad.
    duration : float
        s.
    """

    target_id: int
    omega: tuple[float, float, float]
    a: tuple[tuple[float, ...], ...]
    b: tuple[tuple[float, ...], ...]
    duration: float = DEFAULT_DURATION
    label: str = "default"

    def angles(self, t) -> np.ndarray:
        """(len(t), 3) roll, pitch, yaw at times ``t`` (s), rad."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, 3))
        j = np.arange(1, HARMONICS + 1)
        for i in range(3):
            arg = np.outer(t, j * self.omega[i])
            a = np.asarray(self.a[i])
            out[:, i] = a[0] + np.cos(arg) @ a[1:] + np.sin(arg) @ np.asarray(self.b[i])
        return out

    def rates(self, t) -> np.ndarray:
        """(len(t), 3) angular rates, rad/s (analytic derivative)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, 3))
        j = np.arange(1, HARMONICS + 1)
        for i in range(3):
            w = j * self.omega[i]
            arg = np.outer(t, w)
            a = np.asarray(self.a[i])
            out[:, i] = -np.sin(arg) @ (a[1:] * w) + np.cos(arg) @ (np.asarray(self.b[i]) * w)
        return out

    def to_dict(self) -> dict:
        return {
            "kind": "fourier",
            "target_id": self.target_id,
            "label": self.label,
            "duration": self.duration,
            "omega": list(self.omega),
            "a": [list(r) for r in self.a],
            "b": [list(r) for r in self.b],
        }


@dataclass(frozen=True)
class SampledTarget:
    """A target given as samples (user data), interpolated with a cubic spline.

    Attributes
    ----------
    t : (m,) tuple
        Sample times, s, strictly increasing, starting at 0.
    values : (m, 3) tuple of tuples
        roll, pitch, yaw, rad.
    """

    target_id: int
    t: tuple[float, ...]
    values: tuple[tuple[float, float, float], ...]
    label: str = "user"

    @property
    def duration(self) -> float:
        return self.t[-1]

    def _spline(self):
        from scipy.interpolate import CubicSpline

        return CubicSpline(np.asarray(self.t), np.asarray(self.values), axis=0, bc_type="natural")

    def angles(self, t) -> np.ndarray:
        return self._spline()(np.atleast_1d(np.asarray(t, dtype=float)))

    def rates(self, t) -> np.ndarray:
        return self._spline()(np.atleast_1d(np.asarray(t, dtype=float)), 1)

    def to_dict(self) -> dict:
        return {
            "kind": "sampled",
            "target_id": self.target_id,
            "label": self.label,
            "t": list(self.t),
            "values": [list(v) for v in self.values],
        }


Target = FourierTarget | SampledTarget


def target_from_dict(d: dict) -> Target:
    if d.get("kind") == "sampled":
        return SampledTarget(int(d["target_id"]), tuple(d["t"]), tuple(tuple(v) for v in d["values"]), d.get("label", "user"))
    return FourierTarget(
        int(d["target_id"]),
        tuple(d["omega"]),
        tuple(tuple(r) for r in d["a"]),
        tuple(tuple(r) for r in d["b"]),
        float(d.get("duration", DEFAULT_DURATION)),
        d.get("label", "default"),
    )


def check_bounds(target: Target, duration: float | None = None, dense_points: int = 5001) -> tuple[float, float]:
    """(max |θ|, max |θ̇|) over ``dense_points`` samples of [0, duration], rad and rad/s."""
    T = target.duration if duration is None else duration
    t = np.linspace(0.0, T, dense_points)
    return float(np.abs(target.angles(t)).max()), float(np.abs(target.rates(t)).max())


def generate_fourier_targets(
    count: int = DEFAULT_COUNT,
    seed: int = DEFAULT_SEED,
    duration: float = DEFAULT_DURATION,
    dense_points: int = 5001,
    rate_fraction: tuple[float, float] = (0.4, 1.0),
) -> list[FourierTarget]:
    """Seeded random Fourier targets satisfying the bounds of docs/model.md §3 (see module docstring)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, dense_points)
    j = np.arange(1, HARMONICS + 1)
    out = []
    for k in range(count):
        omega, A, B = [], [], []
        for _axis in range(3):
            w = rng.uniform(0.25, 1.0) * 2 * math.pi / duration
            a = rng.normal(0.0, 1.0 / j**2)
            b = rng.normal(0.0, 1.0 / j**2)
            arg = np.outer(t, j * w)
            theta = -a.sum() + np.cos(arg) @ a + np.sin(arg) @ b
            rate = -np.sin(arg) @ (a * j * w) + np.cos(arg) @ (b * j * w)
            scale = rng.uniform(*rate_fraction) * RATE_BOUND / np.abs(rate).max()
            peak = np.abs(theta).max() * scale
            if peak > ANGLE_BOUND * 0.999:
                scale *= ANGLE_BOUND * 0.999 / peak
            a, b = a * scale, b * scale
            omega.append(float(w))
            A.append((float(-a.sum()),) + tuple(float(x) for x in a))
            B.append(tuple(float(x) for x in b))
        tgt = FourierTarget(k, tuple(omega), tuple(A), tuple(B), duration)
        th, rt = check_bounds(tgt, dense_points=dense_points)
        assert th <= ANGLE_BOUND and rt <= RATE_BOUND * (1 + 1e-12), (k, th, rt)
        out.append(tgt)
    return out


DEFAULT_TARGETS_FILE = "targets_default.json"


def write_default_targets(path: Path | None = None) -> Path:
    """Regenerate the shipped default target set (only when deliberately changing it)."""
    path = path or Path(__file__).parent / "data" / DEFAULT_TARGETS_FILE
    targets = generate_fourier_targets()
    doc = {
        "description": "tailmorph default target set: 100 fifth-degree Fourier torso trajectories (roll, pitch, yaw; rad) over 0.5 s",
        "generator": "tailmorph.targets.generate_fourier_targets",
        "seed": DEFAULT_SEED,
        "count": DEFAULT_COUNT,
        "duration": DEFAULT_DURATION,
        "targets": [t.to_dict() for t in targets],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1))
    return path


@lru_cache(maxsize=1)
def _default_targets() -> tuple[FourierTarget, ...]:
    text = resources.files("tailmorph").joinpath("data", DEFAULT_TARGETS_FILE).read_text()
    return tuple(target_from_dict(d) for d in json.loads(text)["targets"])  # type: ignore[misc]


def default_targets(ids=None) -> list[FourierTarget]:
    """The shipped default targets (all 100, or those with the given ids)."""
    allt = _default_targets()
    if ids is None:
        return list(allt)
    out = []
    for i in ids:
        if not 0 <= int(i) < len(allt):
            raise TargetError(f"target id {i} is out of range: the default set has ids 0…{len(allt) - 1}")
        out.append(allt[int(i)])
    return out


def load_targets_csv(
    path: str | Path,
    units: str | None = None,
    duration: float = DEFAULT_DURATION,
    target_id: int = 0,
    time_tolerance: float = 1e-6,
    rate_bound: float = RATE_BOUND,
) -> SampledTarget:
    """Read a user target from CSV with columns ``t, roll, pitch, yaw``.

    Units are ``"deg"`` or ``"rad"``: given by ``units``, or by a first comment
    line ``# units: deg``, or by column names like ``roll_deg``/``roll [rad]``.
    Time must start at 0, increase strictly and end at ``duration`` (± ``time_tolerance`` s).
    Angles must satisfy θ(0) = 0 (within 1e-6 rad), and the interpolating
    spline |θ| ≤ 180° and |θ̇| ≤ ``rate_bound`` (default 360°/s), checked on
    5001 points.
    """
    import io

    import pandas as pd

    from .textfile import TextFileError, read_user_text

    path = Path(path)
    if not path.exists():
        raise TargetError(f"{path}: file not found")
    try:
        text = read_user_text(path, "a targets file", "a CSV text file with columns t, roll, pitch, yaw")
    except TextFileError as exc:
        raise TargetError(str(exc)) from None
    header_units = None
    for line in text.splitlines():
        s = line.strip().lower()
        if s.startswith("#") and "units" in s:
            header_units = "deg" if "deg" in s else "rad" if "rad" in s else None
    try:
        df = pd.read_csv(io.StringIO(text), comment="#")
    except pd.errors.EmptyDataError:
        raise TargetError(f"{path}: no header row (only comments or blank lines); need columns t, roll, pitch, yaw") from None
    except Exception as exc:  # pandas raises several types for malformed CSV
        raise TargetError(f"{path}: cannot be read as CSV ({exc})") from exc
    norm = {}
    col_units = set()
    for c in df.columns:
        key = str(c).strip().lower()
        for u in ("deg", "rad"):
            if u in key and key.split("[")[0].split("_")[0].strip() in ("roll", "pitch", "yaw"):
                col_units.add(u)
        base = key.split("[")[0].split("(")[0].strip().removesuffix("_deg").removesuffix("_rad").removesuffix("_s")
        norm[c] = {"time": "t"}.get(base, base)
    df = df.rename(columns=norm)
    missing = [c for c in ("t", "roll", "pitch", "yaw") if c not in df.columns]
    if missing:
        header = ",".join(map(str, df.columns))
        sep = next((f" (the columns look separated by {name}: use commas)" for ch, name in ((";", "semicolons"), ("\t", "tabs"))
                    if ch in header), "")
        raise TargetError(f"{path}: missing column(s) {missing}; need t, roll, pitch, yaw (found {list(df.columns)}){sep}")
    if len(df) < 2:
        raise TargetError(f"{path}: {len(df)} row(s) of samples under the header; need at least two (t = 0 and t = end)")
    unit = units or header_units or (col_units.pop() if len(col_units) == 1 else None)
    if unit not in ("deg", "rad"):
        raise TargetError(
            f"{path}: angle units unknown; give --units deg or --units rad (in Python: units=\"deg\"), add a first line "
            "'# units: deg' to the file, or name the columns roll_deg, pitch_deg, yaw_deg (or _rad)"
        )
    for c in ("t", "roll", "pitch", "yaw"):
        bad = pd.to_numeric(df[c], errors="coerce").isna()
        if bad.any():
            r = int(np.flatnonzero(bad.to_numpy())[0])
            raise TargetError(f"{path}: row {r + 2}, column {c!r}: not a number ({df[c].iloc[r]!r})")
    t = df["t"].to_numpy(float)
    vals = df[["roll", "pitch", "yaw"]].to_numpy(float)
    if unit == "deg":
        vals = np.radians(vals)
    dt = np.diff(t)
    if np.any(dt <= 0):
        r = int(np.flatnonzero(dt <= 0)[0])
        raise TargetError(f"{path}: row {r + 3}, column 't': time must increase strictly ({t[r]} then {t[r + 1]})")
    if abs(t[0]) > time_tolerance or abs(t[-1] - duration) > time_tolerance:
        raise TargetError(f"{path}: column 't' must run from 0 to {duration} s, got {t[0]} … {t[-1]} s")
    if np.any(np.abs(vals[0]) > 1e-6):
        raise TargetError(f"{path}: row 2: the target must start at zero (the body starts at rest at zero); got {vals[0]} rad")
    over = np.abs(vals) > ANGLE_BOUND
    if over.any():
        r, c = map(int, np.argwhere(over)[0])
        raise TargetError(f"{path}: row {r + 2}, column {AXES[c]!r}: |angle| exceeds 180°")
    t = t.copy()
    t[-1] = duration
    target = SampledTarget(target_id, tuple(t), tuple(tuple(v) for v in vals), label=path.name)
    # The bounds of docs/model.md §3 must hold on the interpolating spline, not only at the samples.
    dense = np.linspace(0.0, duration, 5001)
    ang, rate = np.abs(target.angles(dense)), np.abs(target.rates(dense))
    if ang.max() > ANGLE_BOUND:
        i, c = np.unravel_index(int(np.argmax(ang)), ang.shape)
        raise TargetError(f"{path}: column {AXES[c]!r}: the interpolated target exceeds 180° near t = {dense[i]:.3f} s")
    if rate.max() > rate_bound:
        i, c = np.unravel_index(int(np.argmax(rate)), rate.shape)
        raise TargetError(
            f"{path}: column {AXES[c]!r}: the target turns at {np.degrees(rate.max()):.0f}°/s near t = {dense[i]:.3f} s, "
            f"over the {np.degrees(rate_bound):.0f}°/s bound (pass rate_bound= to allow it)"
        )
    return target


def scaled_target(target: FourierTarget, factor: float) -> FourierTarget:
    """``target`` with every Fourier coefficient × ``factor``: angles and rates scale by ``factor``.

    Used by the sensitivity study to make the target set gentler (< 1) or harsher (> 1); a
    factor above 1 can exceed the study's bounds (±180°, ±360°/s) — on purpose, the torso
    state bounds then limit what can be tracked.
    """
    if not isinstance(target, FourierTarget):
        raise TargetError(f"target {target.target_id}: only Fourier targets can be scaled, got {type(target).__name__}")
    if not factor > 0:
        raise TargetError(f"target scale factor must be > 0, got {factor!r}")
    a = tuple(tuple(factor * x for x in row) for row in target.a)
    b = tuple(tuple(factor * x for x in row) for row in target.b)
    return FourierTarget(target.target_id, target.omega, a, b, target.duration, f"{target.label}×{factor:g}")


def with_duration(target: FourierTarget, duration: float) -> FourierTarget:
    """The same Fourier series over a trial of ``duration`` s (shorter: its start; longer: it continues)."""
    if not isinstance(target, FourierTarget):
        raise TargetError(f"target {target.target_id}: only Fourier targets can change duration")
    if not duration > 0:
        raise TargetError(f"duration must be > 0 s, got {duration!r}")
    return FourierTarget(target.target_id, target.omega, target.a, target.b, float(duration), target.label)


if __name__ == "__main__":  # pragma: no cover
    print(write_default_targets())
