"""Skeleton → tail design.

Grouping (``--links k``): the measured series Ca1…CaN is cut into k contiguous
groups with **equal numbers of vertebrae** (sizes differ by at most one; the
N mod k extra vertebrae go to the proximal groups). Each group becomes one
link whose length is the sum of its centrum lengths. Why equal counts and not
equal lengths: each link then stands for the same number of intervertebral
joints, and its length carries the bones' own pattern — equal-length groups
would by construction turn every tail into the uniform tail it is compared
with. ``--per-vertebra`` makes one link per vertebra (the real morphology).

Scaling: by default the study's body plan (tail 1.5 m and 1.5 kg, torso 5 kg,
0.3 × 1.0 × 0.3 m): only the specimen's *proportions* are kept. Alternatively
the animal's own body: :func:`animal_body_plan` (tail length = the measured
total, in m, unless given).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.config import BodyPlan, DesignError, TailDesign


class PredictError(ValueError):
    """Bad prediction input; the message says which option or parameter to change."""


def group_vertebrae(n_vertebrae: int, k: int) -> list[list[int]]:
    """Contiguous groups of vertebra numbers (1-based) with sizes differing by at most one, larger groups proximal."""
    if k < 1:
        raise PredictError(f"--links must be >= 1, got {k}")
    if k > n_vertebrae:
        raise PredictError(f"--links {k} is more than the specimen's {n_vertebrae} vertebrae; use --links <= {n_vertebrae} or --per-vertebra")
    return [list(map(int, g + 1)) for g in np.array_split(np.arange(n_vertebrae), k)]


@dataclass(frozen=True)
class SkeletalDesign:
    """A design made from a specimen: the design, the grouping and the source lengths (mm)."""

    specimen: str
    design: TailDesign
    grouping: tuple[tuple[int, ...], ...]
    vertebra_lengths_mm: tuple[float, ...]
    mode: str  # "per-vertebra" or "links"

    @property
    def n_links(self) -> int:
        return self.design.n_links

    def grouping_labels(self) -> list[str]:
        return [f"Ca{g[0]}" if len(g) == 1 else f"Ca{g[0]}–Ca{g[-1]}" for g in self.grouping]

    @property
    def link_lengths_mm(self) -> tuple[float, ...]:
        """Measured length of each link, mm: the sum of its vertebrae's centrum lengths."""
        return tuple(float(sum(self.vertebra_lengths_mm[v - 1] for v in g)) for g in self.grouping)

    @property
    def model_scale(self) -> float:
        """Modelled tail length / measured tail length (m / m): how much the design scales the animal."""
        return self.design.body.tail_length / (sum(self.vertebra_lengths_mm) / 1000.0)

    def to_dict(self) -> dict:
        """Specimen, mode, link lengths as modelled (``lengths``, m) and as measured (``link_lengths_mm``), grouping
        labels, measured vertebra lengths and their total (mm), ``model_scale`` and body plan (``prediction.json``)."""
        return {
            "specimen": self.specimen,
            "mode": self.mode,
            "lengths": list(self.design.lengths),
            "link_lengths_mm": list(self.link_lengths_mm),
            "grouping": self.grouping_labels(),
            "vertebra_lengths_mm": list(self.vertebra_lengths_mm),
            "measured_total_mm": float(sum(self.vertebra_lengths_mm)),
            "model_scale": self.model_scale,
            "body": self.design.body.to_dict(),
        }


def animal_body_plan(
    vertebra_lengths_mm,
    body_mass: float,
    tail_mass: float,
    torso_box: tuple[float, float, float],
    tail_width: float | None = None,
    tail_length: float | None = None,
) -> BodyPlan:
    """The animal's own body plan: torso mass ``body_mass`` kg (without the tail), box in m, tail mass kg.

    The tail length defaults to the sum of the measured centra (mm → m); its
    cross-section is square with side ``tail_width`` (default: 10 % of the tail length / 1.5,
    i.e. the study's 0.1 m : 1.5 m proportion).
    """
    total_m = float(np.sum(vertebra_lengths_mm)) / 1000.0 if tail_length is None else float(tail_length)
    width = tail_width if tail_width is not None else total_m * 0.1 / 1.5
    try:
        return BodyPlan(torso_mass=body_mass, torso_box=tuple(torso_box), tail_mass=tail_mass, tail_box=(width, total_m, width))
    except DesignError as exc:
        raise PredictError(f"body plan: {exc}") from exc


def skeletal_design(
    specimen: str,
    vertebra_lengths_mm,
    links: int | None = None,
    per_vertebra: bool = False,
    body: BodyPlan | None = None,
) -> SkeletalDesign:
    """Build the tail design of a measured series (see the module docstring).

    The lengths are the specimen's, whatever they are: ``Limits.min_link_length`` bounds
    *optimised* lengths only (``--variable-lengths``), so a short lumped link (the dolphin's
    4th of 4 is 0.179 m) is built, not refused.
    """
    lengths = np.asarray(vertebra_lengths_mm, dtype=float)
    if lengths.ndim != 1 or lengths.size < 1 or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise PredictError(f"specimen {specimen}: vertebral lengths must be positive numbers, got {lengths}")
    body = body or BodyPlan()
    if per_vertebra == (links is not None):
        raise PredictError("give exactly one of --per-vertebra or --links k")
    groups = [[i + 1] for i in range(lengths.size)] if per_vertebra else group_vertebrae(lengths.size, int(links))
    link_mm = np.array([lengths[np.asarray(g) - 1].sum() for g in groups])
    design = TailDesign.from_proportions(link_mm, body=body)
    return SkeletalDesign(specimen, design, tuple(tuple(g) for g in groups), tuple(float(x) for x in lengths), "per-vertebra" if per_vertebra else "links")
