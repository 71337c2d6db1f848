"""Cross-checks over all observations of a file, and the tidy frame.

Checks made here (per specimen, across every sheet and table):

* species and group are given (somewhere), agree wherever they are repeated,
  and the group is an allowed label (:data:`~.schema.GROUP_ALIASES`);
* each vertebra number appears once; numbering starts at Ca1 and has no gaps;
* suspicious values (warnings, never edits) — see :func:`suspicious_values`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .tables import AttrObs, LengthObs, Observations, Where
from ..schema import ALL_GROUPS, TIDY_COLUMNS, UNSPECIFIED_SOURCE, canonical_group
from .issues import Collector

#: An interior vertebra more than this factor longer than both neighbours (or shorter
#: than both by this factor) is flagged.
SPIKE_FACTOR = 1.5
#: Ca1 differing from Ca2 by more than this factor is flagged (Ca1 is the normalising length).
CA1_FACTOR = 2.0


def suspicious_values(lengths: np.ndarray) -> list[tuple[int, str]]:
    """Suspicious-but-possible lengths in one specimen: ``[(vertebra, reason)]``.

    Parameters
    ----------
    lengths : (n,) array
        Centrum lengths (any unit), Ca1 first, complete (no gaps).

    Returns
    -------
    list of (int, str)
        1-based vertebra number and a sentence for each flagged value.

    Notes
    -----
    The rule (warnings only; the value is kept as written):

    * an interior vertebra ``i`` (``1 < i < n``) with
      ``L[i] > 1.5 * max(L[i-1], L[i+1])`` ("far longer than both neighbours") or
      ``L[i] < min(L[i-1], L[i+1]) / 1.5`` ("far shorter than both neighbours").
      If ``L[i]`` is 8–12 times (or 1/12–1/8 of) the neighbours' mean the
      message adds "likely a misplaced decimal point";
    * Ca1 more than twice, or less than half, Ca2 (Ca1 normalises every length).

    Tail profiles rise, plateau and fall smoothly, so a single vertebra far
    outside both neighbours is more often a typing slip than anatomy.
    """
    L = np.asarray(lengths, dtype=float)
    out: list[tuple[int, str]] = []
    n = len(L)
    if n >= 2 and (L[0] > CA1_FACTOR * L[1] or L[0] < L[1] / CA1_FACTOR):
        out.append((1, f"Ca1 ({L[0]:g}) differs from Ca2 ({L[1]:g}) by more than a factor {CA1_FACTOR:g}; "
                       "every normalised length is divided by Ca1, so check it"))
    for i in range(1, n - 1):
        lo, hi = min(L[i - 1], L[i + 1]), max(L[i - 1], L[i + 1])
        ratio = L[i] / (0.5 * (L[i - 1] + L[i + 1]))
        typo = " — likely a misplaced decimal point" if 8 <= ratio <= 12 or 1 / 12 <= ratio <= 1 / 8 else ""
        if L[i] > SPIKE_FACTOR * hi:
            out.append((i + 1, f"Ca{i + 1} ({L[i]:g}) is far longer than both neighbours "
                               f"({L[i - 1]:g}, {L[i + 1]:g}){typo}"))
        elif L[i] < lo / SPIKE_FACTOR:
            out.append((i + 1, f"Ca{i + 1} ({L[i]:g}) is far shorter than both neighbours "
                               f"({L[i - 1]:g}, {L[i + 1]:g}){typo}"))
    return out


def _fmt(w: Where) -> str:
    return f"sheet {w.sheet!r} row {w.row}"


def _resolve_attr(spec: str, attr: str, found: list[AttrObs], log: Collector) -> str | None:
    """The single value of ``attr`` for ``spec``; conflicts and bad groups are errors."""
    values: dict[str, AttrObs] = {}
    for o in found:
        value = o.value
        if attr == "group":
            g = canonical_group(value)
            if g is None:
                log.error(f"unknown group label {value!r}; allowed: {', '.join(ALL_GROUPS)} "
                          "(aliases: IM, NS, non-specialist, ...)", **o.where.kw(spec))
                continue
            value = g
        key = value if attr == "group" else " ".join(value.lower().split())
        if key not in values:
            values[key] = o
            if len(values) > 1:
                first = next(iter(values.values()))
                log.error(f"{attr} {o.value!r} here, but {first.value!r} at {_fmt(first.where)}", **o.where.kw(spec))
    if not values:
        return None
    first_key, first = next(iter(values.items()))
    return first_key if attr == "group" else first.value


def assemble(obs: Observations, log: Collector) -> pd.DataFrame:
    """Run the cross-checks and build the tidy frame (see :mod:`.schema` for its columns)."""
    by_spec: dict[str, list[LengthObs]] = {}
    for o in obs.lengths:
        by_spec.setdefault(o.specimen, []).append(o)
    attrs: dict[str, dict[str, list[AttrObs]]] = {}
    for a in obs.attrs:
        attrs.setdefault(a.specimen, {}).setdefault(a.attr, []).append(a)

    # missing species/group columns in long tables
    covered: dict[str, set[str]] = {"species": set(), "group": set()}
    if not obs.has_metadata:
        for attr, where, specs in obs.missing_attr_columns:
            log.error(f"required column {attr!r} not found in the header row (or give it in a metadata sheet: "
                      "specimen, species, group, family, source)", sheet=where.sheet, row=where.row, column=attr)
            covered[attr] |= specs

    for spec in attrs:
        if spec not in by_spec and spec not in obs.first_seen:
            w = attrs[spec][next(iter(attrs[spec]))][0].where
            log.warn("specimen is listed in the metadata but has no measurements", **w.kw(spec))

    rows = []
    for spec in list(obs.first_seen) + [s for s in by_spec if s not in obs.first_seen]:
        if spec not in by_spec:
            continue  # its columns/rows had errors only (already reported)
        found = attrs.get(spec, {})
        meta = {a: _resolve_attr(spec, a, found.get(a, []), log) for a in ("species", "group", "family", "source")}
        for a in ("species", "group"):
            if meta[a] is None and spec not in covered[a]:
                log.error(f"no {a} given for this specimen (add it to its rows or to a metadata sheet)",
                          **obs.first_seen.get(spec, by_spec[spec][0].where).kw(spec))
        verts: dict[int, LengthObs] = {}
        for o in by_spec[spec]:  # duplicates were reported (and dropped) while reading
            verts.setdefault(o.vertebra, o)
        numbers = sorted(verts)
        expected = set(range(1, numbers[-1] + 1))
        absent = sorted(expected - set(numbers) - {v for s, v in obs.reported if s == spec})
        if spec not in obs.numbering_reported and absent:
            if 1 in absent:
                log.error(f"no Ca1 for this specimen (its first vertebra is Ca{numbers[0]}); the tail starts at "
                          "Ca1, the first free vertebra after the sacrum", **verts[numbers[0]].where.kw(spec))
            skipped = [v for v in absent if v > 1]
            if skipped:
                nxt = min(v for v in numbers if v > skipped[0])
                log.error(f"vertebra number(s) skipped: {', '.join(f'Ca{v}' for v in skipped)}",
                          **verts[nxt].where.kw(spec))
        complete = numbers == list(range(1, len(numbers) + 1)) and len(verts) == len(by_spec[spec])
        if complete:
            L = np.array([verts[v].length_mm for v in numbers])
            for v, reason in suspicious_values(L):
                log.warn(reason + " (kept as written)", **verts[v].where.kw(spec))
            if len(L) < 2:
                log.warn(f"only {len(L)} vertebra(e) measured; some metrics are undefined (NaN)",
                         **verts[1].where.kw(spec))
        for v in numbers:
            o = verts[v]
            rows.append({
                "specimen": spec,
                "species": meta["species"],
                "group": meta["group"],
                "family": meta["family"] if meta["family"] is not None else np.nan,
                "vertebra": v,
                "length_mm": o.length_mm,
                "source": meta["source"] if meta["source"] is not None else UNSPECIFIED_SOURCE,
                "notes": o.notes if o.notes is not None else np.nan,
                "file": log.file,
                "sheet": o.where.sheet,
                "row": o.where.row,
                "column": o.where.column,
            })
    df = pd.DataFrame(rows, columns=list(TIDY_COLUMNS))
    return coerce_tidy(df)


def coerce_tidy(df: pd.DataFrame) -> pd.DataFrame:
    """Give a tidy frame its documented dtypes (object strings, int vertebra and row, float length)."""
    df = df.copy()
    df["vertebra"] = df["vertebra"].astype(int)
    df["row"] = df["row"].astype(int)
    df["length_mm"] = df["length_mm"].astype(float)
    for c in ("specimen", "species", "group", "source", "file", "sheet", "column"):
        df[c] = df[c].astype(object)
    return df.reset_index(drop=True)
