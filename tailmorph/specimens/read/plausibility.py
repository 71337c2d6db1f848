"""Are the lengths those of a mammal's caudal series? Magnitude bounds, the file's unit when none is declared.

A units slip (metres or centimetres typed under a millimetre header) gives numbers
that are each a valid length, and every Ca1-normalised metric is blind to it; a
prediction rescales the tail and hides it too. So each specimen's lengths, in mm
after unit conversion, are checked against wide but physical bounds
(:data:`BOUNDS`):

=====================  ===========  ===================================================
check                  bound        why
=====================  ===========  ===================================================
each centrum           ≥ 0.2 mm     the smallest mammals' (shrews', bats') distal
                                    caudal centra are about 0.3 mm long
each centrum           ≤ 500 mm     the largest caudal centra (great whales) are a few
                                    tens of cm long
longest centrum        ≥ 1 mm       even the smallest mammals' longest caudal centra
                                    are about 1.5 mm or more
sum of the centra      ≥ 10 mm      the shortest measured mammal tails are about 1 cm
sum of the centra      ≤ 10 m       the longest tail, the blue whale's, is about 7–8 m
=====================  ===========  ===================================================

A specimen outside them is an **error** (a warning with ``allow_implausible=True``,
CLI ``--allow-implausible``, for real outliers or partial series). When all of a
specimen's lengths share one unit and another unit (mm, cm, m) would make them
plausible, one error at the specimen's first length says so and how to fix it
("values look like metres: use unit m or multiply them by 1000"); otherwise each
implausible centrum is reported at its cell and the sums at the specimen's first
length. A centimetre series typed as mm is caught when its longest centrum
falls under 1 mm (rodent-sized tails and smaller); for larger animals cm read as
mm still look like a small mammal's tail, which no magnitude check can tell.

Undeclared units (no cell, row, column or header states one) are inferred once
per file (:func:`infer_file_unit`): mm when the file's undeclared lengths are
plausible in mm, else the one unit (cm or m) in which they all are, with a
warning at each table or column that says which unit was read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .issues import Collector
from .observations import LengthObs, Observations
from .units import CM, MM, UNIT_NAMES, UNIT_WORDS, M

#: Appended to a refusal: how to keep values that are right.
OVERRIDE_HINT = ("If the values are right (an unusual animal, a partial series), allow them with --allow-implausible "
                 "(Python: allow_implausible=True).")
#: Appended to the warning that replaces a refusal under the override.
ALLOWED_NOTE = "(kept: implausible values allowed by --allow-implausible / allow_implausible=True)"


@dataclass(frozen=True)
class MammalBounds:
    """Wide but physical bounds of a mammal's caudal centrum lengths, mm (see the module docstring).

    Attributes
    ----------
    min_centrum_mm, max_centrum_mm : float
        Bounds of every centrum length, mm.
    min_longest_mm : float
        Lower bound of a specimen's longest centrum, mm.
    min_total_mm, max_total_mm : float
        Bounds of the sum of a specimen's centrum lengths, mm.
    """

    min_centrum_mm: float = 0.2
    max_centrum_mm: float = 500.0
    min_longest_mm: float = 1.0
    min_total_mm: float = 10.0
    max_total_mm: float = 10_000.0

    def __post_init__(self):
        if not 0 < self.min_centrum_mm <= self.min_longest_mm <= self.max_centrum_mm:
            raise ValueError("need 0 < min_centrum_mm <= min_longest_mm <= max_centrum_mm")
        if not 0 < self.min_total_mm < self.max_total_mm:
            raise ValueError("need 0 < min_total_mm < max_total_mm")


#: The bounds every file is checked against.
BOUNDS = MammalBounds()


def implausibilities(lengths_mm, bounds: MammalBounds = BOUNDS, vertebrae=None) -> list[tuple[int | None, str]]:
    """What is implausible about one specimen: ``[(index or None, reason)]``.

    Parameters
    ----------
    lengths_mm : (n,) array-like
        Centrum lengths, mm, in vertebra order (Ca1 first).
    bounds : MammalBounds
    vertebrae : (n,) array-like of int, optional
        Vertebra numbers of the lengths, for the messages (default 1..n).

    Returns
    -------
    list of (int or None, str)
        ``index`` is the 0-based position of an implausible centrum, ``None`` for a
        whole-specimen reason (longest centrum, sum). Empty when plausible.
    """
    L = np.asarray(lengths_mm, dtype=float)
    out: list[tuple[int | None, str]] = []
    if L.size == 0:
        return out
    b = bounds
    ca = [int(v) for v in vertebrae] if vertebrae is not None else list(range(1, L.size + 1))
    for i, x in enumerate(L):
        if x < b.min_centrum_mm:
            out.append((i, f"Ca{ca[i]} is {x:g} mm, shorter than any mammal's caudal centrum "
                           f"(under {b.min_centrum_mm:g} mm)"))
        elif x > b.max_centrum_mm:
            out.append((i, f"Ca{ca[i]} is {x:g} mm, longer than any mammal's caudal centrum "
                           f"(over {b.max_centrum_mm:g} mm; the largest, of great whales, are a few tens of cm)"))
    k = int(np.argmax(L))
    if b.min_centrum_mm <= L[k] < b.min_longest_mm:
        out.append((None, f"the longest centrum (Ca{ca[k]}) is {L[k]:g} mm, under {b.min_longest_mm:g} mm: even the "
                          "smallest mammals' longest caudal centra are about 1.5 mm"))
    total = float(L.sum())
    if total < b.min_total_mm and not any(i is not None for i, _ in out):
        out.append((None, f"the centra add up to {total:g} mm, under {b.min_total_mm:g} mm (the shortest mammal "
                          "tails are about 1 cm)"))
    elif total > b.max_total_mm:
        out.append((None, f"the centra add up to {total / 1000:g} m, over {b.max_total_mm / 1000:g} m (the longest "
                          "mammal tail, the blue whale's, is about 7-8 m)"))
    return out


def is_plausible(lengths_mm, bounds: MammalBounds = BOUNDS) -> bool:
    """Whether one specimen's lengths (mm, Ca1 first) pass every bound."""
    return not implausibilities(lengths_mm, bounds)


def _by_specimen(lengths: list[LengthObs]) -> dict[str, list[LengthObs]]:
    out: dict[str, list[LengthObs]] = {}
    for o in lengths:
        out.setdefault(o.specimen, []).append(o)
    return {s: sorted(items, key=lambda o: o.vertebra) for s, items in out.items()}


def infer_file_unit(obs: Observations, log: Collector, bounds: MammalBounds = BOUNDS) -> float | None:
    """Give every undeclared length of the file one unit, inferred from the magnitudes; warn where.

    The unit is mm when every specimen with undeclared lengths is plausible in mm;
    else the one unit among cm and m in which all are; else mm (the magnitude
    check then reports them). Returns the factor chosen, ``None`` when every
    length declares its unit.
    """
    undeclared = [o for o in obs.lengths if o.factor is None]
    if not undeclared:
        return None
    specs = _by_specimen(obs.lengths)
    affected = [specs[s] for s in dict.fromkeys(o.specimen for o in undeclared)]

    def fits(f: float) -> bool:
        return all(is_plausible([o.value * (f if o.factor is None else o.factor) for o in items], bounds)
                   for items in affected)

    fitting = [f for f in (MM, CM, M) if fits(f)]
    chosen = fitting[0] if len(fitting) == 1 or MM in fitting else MM
    for o in undeclared:
        o.factor = chosen
        o.unit_inferred = True
    for site in obs.unit_sites:
        if chosen == MM:
            msg = f"no unit declared for {site.what} (header, unit column or cell); assumed mm"
        else:
            name = UNIT_NAMES[chosen]
            msg = (f"no unit declared for {site.what} (header, unit column or cell); read as {name}: in mm these "
                   f"lengths are implausible for a mammal's caudal series, in {name} they are plausible. "
                   "State the unit to be sure")
        log.warn(msg, **site.where.kw(site.specimen))
    return chosen


def _scale_words(k: float) -> str:
    return f"multiply them by {k:g}" if k > 1 else f"divide them by {1 / k:g}"


def _explanation(items: list[LengthObs], bounds: MammalBounds) -> str | None:
    """'values look like metres: ...' when one other unit makes the whole specimen plausible."""
    factors = {o.factor for o in items}
    if len(factors) != 1:
        return None
    fu = factors.pop()
    x = np.array([o.value for o in items])
    alt = [fv for fv in (MM, CM, M) if fv != fu and is_plausible(x * fv, bounds)]
    if not alt:
        return None
    u = UNIT_NAMES[fu]
    how = f"read as {u} (no unit declared)" if items[0].unit_inferred else f"declared in {u}"
    state = (f"{how}, these lengths are implausible for a mammal's caudal series (Ca{items[0].vertebra}.."
             f"Ca{items[-1].vertebra}: {x.min():g}-{x.max():g} {u}, sum {x.sum():g} {u})")
    looks = " or ".join(UNIT_WORDS[f] for f in alt)
    units = " or ".join(UNIT_NAMES[f] for f in alt)
    scale = " or ".join(_scale_words(f / fu) for f in alt)
    return (f"{state}: the values look like {looks}: use unit {units} (in the header, a unit column or the cell) "
            f"or {scale}")


def check_plausibility(obs: Observations, log: Collector, allow: bool = False,
                       bounds: MammalBounds = BOUNDS) -> None:
    """Check every specimen's lengths against ``bounds``; errors (warnings when ``allow``) go to ``log``.

    Every length must have its unit (call :func:`infer_file_unit` first).
    """
    report = log.warn if allow else log.error
    tail = ALLOWED_NOTE if allow else OVERRIDE_HINT
    for spec, items in _by_specimen(obs.lengths).items():
        found = implausibilities([o.length_mm for o in items], bounds, [o.vertebra for o in items])
        if not found:
            continue
        why = _explanation(items, bounds)
        if why is not None:
            report(f"{why}. {tail}", **items[0].where.kw(spec))
            continue
        for i, reason in found:
            where = items[i].where if i is not None else items[0].where
            report(f"{reason}. {tail}", **where.kw(spec))
