"""Configuration of a tailed body: body plan, physical limits and tail design.

All quantities are SI (kg, m, rad, s, N·m). Local axes: X = width (lateral),
Y = length (long axis), Z = height. Defaults are the study's Table 1
(docs/model.md §2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

#: Relative tolerance on ``sum(lengths) == body.tail_length`` (plus 1e-9 m absolute).
LENGTH_SUM_RTOL = 1e-6


class DesignError(ValueError):
    """An invalid body plan, limit set or tail design; the message names the parameter."""


def _check_positive(name: str, value: float) -> None:
    if value is None or not isinstance(value, (int, float, np.floating, np.integer)):
        raise DesignError(f"{name} must be a number, got {value!r}")
    if math.isnan(value) or math.isinf(value):
        raise DesignError(f"{name} must be finite, got {value!r}")
    if value <= 0:
        raise DesignError(f"{name} must be > 0, got {value!r}")


def _check_box(name: str, box: Sequence[float]) -> tuple[float, float, float]:
    if len(box) != 3:
        raise DesignError(f"{name} must have 3 entries (X width, Y length, Z height), got {box!r}")
    for axis, v in zip("XYZ", box):
        _check_positive(f"{name}[{axis}]", v)
    return tuple(float(v) for v in box)  # type: ignore[return-value]


@dataclass(frozen=True)
class BodyPlan:
    """Torso and tail masses and box dimensions.

    Attributes
    ----------
    torso_mass : float
        Torso mass, kg (default 5).
    torso_box : (3,) tuple
        Torso box (X width, Y length, Z height), m (default 0.3 × 1.0 × 0.3).
    tail_mass : float
        Total tail mass, kg (default 1.5); shared between links in
        proportion to their lengths (uniform density).
    tail_box : (3,) tuple
        Tail envelope (X width, Y total length, Z height), m (default
        0.1 × 1.5 × 0.1). Every link has this cross-section.
    tail_attachment : (3,) tuple or None
        Attachment point of the first tail joint in the torso frame, m.
        ``None`` (default) means the centre of the rear face, (0, −Y/2, 0).
    """

    torso_mass: float = 5.0
    torso_box: tuple[float, float, float] = (0.3, 1.0, 0.3)
    tail_mass: float = 1.5
    tail_box: tuple[float, float, float] = (0.1, 1.5, 0.1)
    tail_attachment: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        _check_positive("torso_mass", self.torso_mass)
        _check_positive("tail_mass", self.tail_mass)
        object.__setattr__(self, "torso_box", _check_box("torso_box", self.torso_box))
        object.__setattr__(self, "tail_box", _check_box("tail_box", self.tail_box))
        if self.tail_attachment is not None:
            att = tuple(float(v) for v in self.tail_attachment)
            if len(att) != 3 or not all(math.isfinite(v) for v in att):
                raise DesignError(f"tail_attachment must be 3 finite numbers, got {self.tail_attachment!r}")
            object.__setattr__(self, "tail_attachment", att)

    @property
    def tail_length(self) -> float:
        """Total tail length Γ, m."""
        return self.tail_box[1]

    @property
    def tail_density(self) -> float:
        """Tail mass per unit length, kg/m."""
        return self.tail_mass / self.tail_length

    @property
    def attachment(self) -> np.ndarray:
        """(3,) attachment point of the tail in the torso frame, m."""
        if self.tail_attachment is None:
            return np.array([0.0, -0.5 * self.torso_box[1], 0.0])
        return np.asarray(self.tail_attachment, dtype=float)

    @property
    def total_mass(self) -> float:
        return self.torso_mass + self.tail_mass

    def with_tail_length(self, tail_length: float) -> "BodyPlan":
        """Same body plan with a different tail length (mass and cross-section kept)."""
        return replace(self, tail_box=(self.tail_box[0], float(tail_length), self.tail_box[2]))

    def to_dict(self) -> dict:
        return {
            "torso_mass": self.torso_mass,
            "torso_box": list(self.torso_box),
            "tail_mass": self.tail_mass,
            "tail_box": list(self.tail_box),
            "tail_attachment": None if self.tail_attachment is None else list(self.tail_attachment),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "BodyPlan":
        known = {"torso_mass", "torso_box", "tail_mass", "tail_box", "tail_attachment"}
        unknown = set(d) - known
        if unknown:
            raise DesignError(f"unknown body-plan parameter(s): {sorted(unknown)}; known: {sorted(known)}")
        kw = dict(d)
        for k in ("torso_box", "tail_box", "tail_attachment"):
            if kw.get(k) is not None:
                kw[k] = tuple(kw[k])
        return cls(**kw)


@dataclass(frozen=True)
class Limits:
    """Physical limits shared by every morphology (docs/model.md §2, §4).

    Attributes
    ----------
    joint_range : float
        Tail joint range of motion, ± rad per DOF (default 60°).
    joint_velocity : float
        Tail joint velocity limit, ± rad/s (default 360°/s).
    torque : float
        Tail joint torque limit, ± N·m (default 5).
    torque_rate : float
        Tail joint torque-rate limit R, ± N·m/s (default 500; the study does not state it).
    total_effort : float
        Bound E on the instantaneous total effort uᵀu, (N·m)² (default 50 =
        2 DOF × 5², the most a one-link tail can reach).
    torso_range : float
        Torso angle bound, ± rad (default 180°).
    torso_velocity : float
        Torso rate bound, ± rad/s (default 360°/s).
    min_link_length : float
        Lower bound on a link length when lengths are decision variables, m (default 0.2).
    """

    joint_range: float = math.radians(60.0)
    joint_velocity: float = math.radians(360.0)
    torque: float = 5.0
    torque_rate: float = 500.0
    total_effort: float = 50.0
    torso_range: float = math.pi
    torso_velocity: float = math.radians(360.0)
    min_link_length: float = 0.2

    def __post_init__(self) -> None:
        for name in (
            "joint_range",
            "joint_velocity",
            "torque",
            "torque_rate",
            "total_effort",
            "torso_range",
            "torso_velocity",
            "min_link_length",
        ):
            _check_positive(name, getattr(self, name))

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, d: dict) -> "Limits":
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise DesignError(f"unknown limit parameter(s): {sorted(unknown)}; known: {sorted(cls.__dataclass_fields__)}")
        return cls(**d)


@dataclass(frozen=True)
class TailDesign:
    """A body plan plus the ordered tail link lengths (base to tip).

    Attributes
    ----------
    lengths : tuple of float
        Link lengths, m, from the torso to the tip. They must sum to
        ``body.tail_length`` within ``LENGTH_SUM_RTOL`` (relative) + 1e-9 m.
    body : BodyPlan
        Masses and boxes. Link i has mass ``body.tail_mass * l_i / Γ``.

    Examples
    --------
    >>> TailDesign.uniform(3).lengths
    (0.5, 0.5, 0.5)
    """

    lengths: tuple[float, ...]
    body: BodyPlan = field(default_factory=BodyPlan)

    def __post_init__(self) -> None:
        try:
            lengths = tuple(float(v) for v in self.lengths)
        except (TypeError, ValueError) as exc:
            raise DesignError(f"lengths must be a sequence of numbers, got {self.lengths!r}") from exc
        if len(lengths) < 1:
            raise DesignError("lengths: a tail needs at least one link (n >= 1), got 0 lengths")
        for i, v in enumerate(lengths):
            if math.isnan(v) or math.isinf(v):
                raise DesignError(f"lengths[{i}] (link {i + 1}) must be finite, got {v!r}")
            if v <= 0:
                raise DesignError(f"lengths[{i}] (link {i + 1}) must be > 0 m, got {v!r}")
        total = sum(lengths)
        target = self.body.tail_length
        if abs(total - target) > LENGTH_SUM_RTOL * target + 1e-9:
            raise DesignError(
                f"lengths sum to {total:.9g} m but the body plan's tail length (tail_box[Y]) is "
                f"{target:.9g} m; rescale the lengths or set BodyPlan.tail_box"
            )
        object.__setattr__(self, "lengths", lengths)
        for i, m in enumerate(self.link_masses):
            if not m > 0:
                raise DesignError(f"link {i + 1} mass must be > 0 kg, got {m!r}")

    @classmethod
    def uniform(cls, n_links: int, body: BodyPlan | None = None) -> "TailDesign":
        """A tail of ``n_links`` equal links spanning the body plan's tail length."""
        body = body or BodyPlan()
        if not isinstance(n_links, (int, np.integer)) or isinstance(n_links, bool):
            raise DesignError(f"n_links must be an integer, got {n_links!r}")
        if n_links < 1:
            raise DesignError(f"n_links must be >= 1, got {n_links}")
        return cls(lengths=(body.tail_length / n_links,) * int(n_links), body=body)

    @classmethod
    def from_proportions(cls, proportions: Sequence[float], body: BodyPlan | None = None) -> "TailDesign":
        """Scale relative lengths (any positive numbers) to the body plan's tail length."""
        body = body or BodyPlan()
        p = np.asarray(proportions, dtype=float)
        if p.ndim != 1 or p.size < 1:
            raise DesignError("proportions must be a non-empty 1-D sequence")
        if not np.all(np.isfinite(p)) or np.any(p <= 0):
            bad = int(np.flatnonzero(~(np.isfinite(p) & (p > 0)))[0])
            raise DesignError(f"proportions[{bad}] must be a finite number > 0, got {p[bad]!r}")
        return cls(lengths=tuple(p / p.sum() * body.tail_length), body=body)

    @property
    def n_links(self) -> int:
        return len(self.lengths)

    @property
    def nq(self) -> int:
        """Configuration dimension: 3 torso angles + 2 per tail link."""
        return 3 + 2 * self.n_links

    @property
    def link_masses(self) -> tuple[float, ...]:
        """Link masses, kg (uniform density along the tail)."""
        return tuple(self.body.tail_density * l for l in self.lengths)

    @property
    def is_uniform(self) -> bool:
        return bool(np.allclose(self.lengths, self.lengths[0], rtol=1e-9, atol=0))


    def to_dict(self) -> dict:
        return {"lengths": list(self.lengths), "body": self.body.to_dict()}

    def summary(self) -> str:
        lines = [
            f"tail design: {self.n_links} link(s), nq = {self.nq}, nu = {2 * self.n_links}",
            f"  torso: {self.body.torso_mass:g} kg, box {' x '.join(f'{v:g}' for v in self.body.torso_box)} m",
            f"  tail:  {self.body.tail_mass:g} kg, length {self.body.tail_length:g} m, "
            f"cross-section {self.body.tail_box[0]:g} x {self.body.tail_box[2]:g} m",
            f"  total mass: {self.body.total_mass:g} kg",
            "  link  length [m]  mass [kg]",
        ]
        for i, (l, m) in enumerate(zip(self.lengths, self.link_masses), start=1):
            lines.append(f"  {i:>4}  {l:10.4f}  {m:9.4f}")
        return "\n".join(lines)


def box_inertia(mass: float, box: Sequence[float]) -> np.ndarray:
    """(3,) principal moments (Ixx, Iyy, Izz) of a uniform box about its centre, kg·m².

    ``box`` is (X, Y, Z) edge lengths; Ixx = m (Y² + Z²) / 12 and cyclically.
    """
    x, y, z = box
    return np.array([mass * (y * y + z * z), mass * (x * x + z * z), mass * (x * x + y * y)]) / 12.0
