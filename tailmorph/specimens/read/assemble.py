"""Cross-checks over all observations of a file, and the tidy frame.

Checks made here (per specimen, across every sheet and table):

* the species is given (somewhere) and agrees wherever it is repeated; so do the
  group (optional: any label, :func:`~tailmorph.specimens.schema.group_label`),
  family and source when given;
* each vertebra number appears once; numbering starts at Ca1 and has no gaps;
* the file's unit where none is declared, and the magnitudes
  (:mod:`.plausibility`: errors unless ``allow_implausible``);
* suspicious values (warnings, never edits) — see :func:`suspicious_values`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..schema import TIDY_COLUMNS, UNSPECIFIED_SOURCE, group_key, group_label
from .columns import accepted_names
from .issues import Collector
from .observations import AttrObs, LengthObs, Observations, Where
from .plausibility import check_plausibility, infer_file_unit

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


def _resolve_attr(spec: str, attr: str, found: list[AttrObs], log: Collector, labels: dict[str, str]) -> str | None:
    """The single value of ``attr`` for ``spec``; a value that disagrees with the first one is an error.

    ``labels`` maps a group key to the file's first spelling of that label (filled here),
    so that ``"Arboreal"`` and ``"arboreal"`` are one group.
    """
    values: dict[str, AttrObs] = {}
    for o in found:
        if attr == "group":
            label = group_label(o.value)
            if label is None:
                continue
            key = group_key(label)
            labels.setdefault(key, label)
        else:
            key = " ".join(o.value.lower().split())
        if key not in values:
            values[key] = o
            if len(values) > 1:
                first = next(iter(values.values()))
                log.error(f"{attr} {o.value!r} here, but {first.value!r} at {_fmt(first.where)}", **o.where.kw(spec))
    if not values:
        return None
    first_key, first = next(iter(values.items()))
    return labels[first_key] if attr == "group" else first.value


def _check_numbering(spec: str, verts: dict[int, LengthObs], obs: Observations, log: Collector) -> None:
    """No Ca1, or skipped numbers (unless already reported where the table was read)."""
    numbers = sorted(verts)
    absent = sorted(set(range(1, numbers[-1] + 1)) - set(numbers) - {v for s, v in obs.reported if s == spec})
    if spec in obs.numbering_reported or not absent:
        return
    if 1 in absent:
        log.error(f"no Ca1 for this specimen (its first vertebra is Ca{numbers[0]}); the tail starts at "
                  "Ca1, the first free vertebra after the sacrum", **verts[numbers[0]].where.kw(spec))
    skipped = [v for v in absent if v > 1]
    if skipped:
        nxt = min(v for v in numbers if v > skipped[0])
        log.error(f"vertebra number(s) skipped: {', '.join(f'Ca{v}' for v in skipped)}", **verts[nxt].where.kw(spec))


def assemble(obs: Observations, log: Collector, allow_implausible: bool = False) -> pd.DataFrame:
    """Run the cross-checks and build the tidy frame (see :mod:`tailmorph.specimens.schema` for its columns).

    ``allow_implausible`` turns the magnitude errors of :mod:`.plausibility` into warnings.
    """
    infer_file_unit(obs, log)
    check_plausibility(obs, log, allow=allow_implausible)
    by_spec: dict[str, list[LengthObs]] = {}
    for o in obs.lengths:
        by_spec.setdefault(o.specimen, []).append(o)
    attrs: dict[str, dict[str, list[AttrObs]]] = {}
    for a in obs.attrs:
        attrs.setdefault(a.specimen, {}).setdefault(a.attr, []).append(a)

    # tables without a species column (and no metadata sheet to give it)
    covered: set[str] = set()
    if not obs.has_metadata:
        for attr, where, specs in obs.missing_attr_columns:
            log.error(f"required column {attr!r} not found in the header row (or give it in a metadata sheet: "
                      f"specimen, species, group, family, source); accepted names: {accepted_names(attr)}",
                      sheet=where.sheet, row=where.row, column=attr)
            covered |= specs

    for spec in attrs:
        if spec not in by_spec and spec not in obs.first_seen:
            w = attrs[spec][next(iter(attrs[spec]))][0].where
            log.warn("specimen is listed in the metadata but has no measurements", **w.kw(spec))

    order = [s for s in list(obs.first_seen) + [s for s in by_spec if s not in obs.first_seen] if s in by_spec]
    labels: dict[str, str] = {}
    meta = {spec: {a: _resolve_attr(spec, a, attrs.get(spec, {}).get(a, []), log, labels)
                   for a in ("species", "group", "family", "source")} for spec in order}
    with_group = [s for s in order if meta[s]["group"] is not None]
    rows = []
    for spec in order:
        here = obs.first_seen.get(spec, by_spec[spec][0].where)
        if meta[spec]["species"] is None and spec not in covered:
            log.error("no species given for this specimen (add it to its rows or to a metadata sheet)", **here.kw(spec))
        if meta[spec]["group"] is None and with_group:
            log.warn(f"no group given for this specimen, while {len(with_group)} other(s) have one: it loads and gets "
                     "metrics, and group tests leave it out", **here.kw(spec))
        verts: dict[int, LengthObs] = {}
        for o in by_spec[spec]:  # duplicates were reported (and dropped) while reading
            verts.setdefault(o.vertebra, o)
        numbers = sorted(verts)
        _check_numbering(spec, verts, obs, log)
        complete = numbers == list(range(1, len(numbers) + 1)) and len(verts) == len(by_spec[spec])
        if complete:
            L = np.array([verts[v].length_mm for v in numbers])
            for v, reason in suspicious_values(L):
                log.warn(reason + " (kept as written)", **verts[v].where.kw(spec))
            if len(L) < 2:
                log.warn(f"only {len(L)} vertebra(e) measured; some metrics are undefined (NaN)",
                         **verts[1].where.kw(spec))
        m = meta[spec]
        for v in numbers:
            o = verts[v]
            rows.append({
                "specimen": spec,
                "species": m["species"],
                "group": m["group"] if m["group"] is not None else np.nan,
                "family": m["family"] if m["family"] is not None else np.nan,
                "vertebra": v,
                "length_mm": o.length_mm,
                "source": m["source"] if m["source"] is not None else UNSPECIFIED_SOURCE,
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
