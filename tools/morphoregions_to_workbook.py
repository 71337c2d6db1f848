"""Convert the MorphoRegions delphinoid datasets into tailmorph's REAL example workbook.

Input: the raw files of the R package MorphoRegions (A. Gillet, K. Jones,
N. Greifer, S. Pierce), copied unchanged into a folder given as ``--input`` (they are not part of
this repository; get them from the MorphoRegions repository): ``dolphin.rda``,
``porpoise.rda``, ``Dolphin.txt``, ``dolphin.Rd``, ``porpoise.Rd``,
``MorphoRegions_vignette.Rmd`` and ``README.md``. The measurements are from
Gillet, Frederich, Pierce & Parmentier (2022) *J. Mammal. Evol.* 29:931-946.

Output: ``data/specimens/real_example_delphinoids_gillet2022.xlsx`` — a README
sheet (citation, dataset, units, how Ca1 was identified, one row per specimen)
and a long-layout sheet ``measurements`` (one row per caudal vertebra:
specimen, species, group, family, vertebra, length_cm, source, notes). Then run
``python tools/sync_package_data.py`` to copy it into the package.

Nothing is typed in by hand: specimen numbers and species come from the
``.Rd`` files, the citation from ``porpoise.Rd``, the dolphin's lumbo-caudal
boundary from the vignette, the lengths (``Lc``) and chevron measurements
(``Hch``, ``Wch``) from the ``.rda`` files. Only the family of each genus and
the group label ``aquatic`` are stated here.

How Ca1 is found (the caudal series is Ca1 .. the last measured vertebra):

* the rule used for every specimen: Ca1 is the first vertebra with a chevron
  (haemal arch) measurement, ``Hch > 0`` or ``Wch > 0``; chevrons mark the
  caudal vertebrae of cetaceans;
* for the dolphin the package vignette documents the lumbo-caudal transition
  (between vertebrae 25 and 26); the script checks that the chevron rule gives
  the same Ca1 and refuses to write the workbook if it does not;
* for the porpoises the boundary is not documented, so their Ca1 is an
  INFERENCE from the chevron rule, and the workbook says so.

Units: ``Lc`` is in cm for the dolphin (the vignette plots it with "scale in
cm"); for the porpoises no unit is documented, and cm is assumed because their
centrum lengths are of the dolphin's size (the README sheet gives the medians).
The workbook keeps the published numbers in cm (``length_cm``); tailmorph
converts them to mm when reading.

Usage::

    python tools/morphoregions_to_workbook.py                       # default input and output
    python tools/morphoregions_to_workbook.py --input DIR -o out.xlsx
"""

from __future__ import annotations

import argparse
import hashlib
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = REPO / "data" / "specimens" / "real_example_delphinoids_gillet2022.xlsx"
DATA_SHEET = "measurements"
WORKBOOK_COLUMNS = ("specimen", "species", "group", "family", "vertebra", "length_cm", "source", "notes")
GROUP = "aquatic"
#: Family of each genus (taxonomy, not data of the files).
FAMILIES = {"Platanista": "Platanistidae", "Phocoena": "Phocoenidae"}
#: Raw files read (all are hashed into the README sheet).
INPUT_FILES = ("dolphin.rda", "porpoise.rda", "Dolphin.txt", "dolphin.Rd", "porpoise.Rd",
               "MorphoRegions_vignette.Rmd", "README.md")
CHEVRON_COLUMNS = ("Hch", "Wch")
POSITION, LENGTH = "Vertebra", "Lc"
CA1_RULE = "Ca1 = the first vertebra with a chevron (haemal arch) measurement (Hch > 0 or Wch > 0)"


class ConversionError(ValueError):
    """A raw file does not hold what the conversion needs; the message names the file."""


@dataclass(frozen=True)
class Series:
    """One specimen's measured column, as read from the raw files."""

    dataset: str  # R object name: dolphin, porpoise1, ...
    file: str  # the .rda file it came from
    specimen: str  # catalogue number, e.g. "SMNS 45653"
    species: str
    frame: pd.DataFrame  # every vertebra of the dataset (positions and the 16 measurements)


@dataclass(frozen=True)
class Caudal:
    """The caudal series of one specimen and how its Ca1 was found."""

    series: Series
    ca1_position: int  # MorphoRegions position ("Vertebra") of Ca1
    documented: bool  # True when the boundary is documented (dolphin), False when inferred
    rule_text: str
    lengths_cm: tuple[float, ...]
    positions: tuple[int, ...]


def _read(path: Path) -> str:
    if not path.is_file():
        raise ConversionError(f"{path}: file not found (expected the MorphoRegions raw files in {path.parent})")
    return path.read_text(encoding="utf-8")


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def parse_dolphin_rd(text: str, name: str = "dolphin.Rd") -> tuple[str, str]:
    """(species, specimen) from ``dolphin.Rd``: "... measurements from Platanista gangetica SMNS 45653"."""
    m = re.search(r"measurements from\s+([A-Z][a-z]+ [a-z]+)\s+([A-Z]+ \d+)", text)
    if not m:
        raise ConversionError(f"{name}: no 'measurements from <Genus species> <COLLECTION number>' in the description")
    return m.group(1), m.group(2)


def parse_porpoise_rd(text: str, name: str = "porpoise.Rd") -> tuple[str, dict[str, str]]:
    """(species, {R object: specimen}) from ``porpoise.Rd``."""
    m = re.search(r"measurements from\s+([A-Z][a-z]+ [a-z]+)\s+", text)
    if not m:
        raise ConversionError(f"{name}: no 'measurements from <Genus species>' in the description")
    pairs = re.findall(r"([A-Z]+ \d+)\s*\(\\code\{(\w+)\}\)", text)
    if not pairs:
        raise ConversionError(f"{name}: no '<COLLECTION number> (\\code{{object}})' pairs in the description")
    return m.group(1), {obj: spec for spec, obj in pairs}


def parse_reference(text: str, name: str = "porpoise.Rd") -> str:
    """The ``\\references{...}`` text of an .Rd file, whitespace collapsed."""
    m = re.search(r"\\references\{(.*?)\}\s*\n", text, flags=re.S)
    if not m:
        raise ConversionError(f"{name}: no \\references{{...}} section")
    return " ".join(m.group(1).split())


def parse_documented_boundary(text: str, name: str = "MorphoRegions_vignette.Rmd") -> int:
    """Position of the dolphin's first caudal vertebra from the vignette.

    The vignette says: "the thoraco-lumbar, lumbo-caudal, and caudal-fluke
    transitions fall between vertebrae 17-18, 25-26, and 35-36"; the
    lumbo-caudal pair's second number is Ca1.
    """
    m = re.search(r"thoraco-lumbar,\s*lumbo-caudal,\s*and caudal-fluke\s+transitions fall between vertebrae\s+"
                  r"(\d+)-(\d+),\s*(\d+)-(\d+),\s*and\s+(\d+)-(\d+)", text)
    if not m:
        raise ConversionError(f"{name}: the sentence giving the dolphin's lumbo-caudal transition was not found")
    last_lumbar, first_caudal = int(m.group(3)), int(m.group(4))
    if first_caudal != last_lumbar + 1:
        raise ConversionError(f"{name}: lumbo-caudal transition {last_lumbar}-{first_caudal} is not between neighbours")
    return first_caudal


def parse_commit(text: str) -> str | None:
    """The MorphoRegions commit named in the folder's README (``at commit 3054e17``), if any."""
    m = re.search(r"at\s+commit\s+([0-9a-f]{7,40})", text)
    return m.group(1) if m else None


def read_rda(path: Path) -> dict[str, pd.DataFrame]:
    """Every object of an ``.rda`` file as a DataFrame (needs the ``rdata`` package)."""
    try:
        import rdata
    except ImportError as exc:  # pragma: no cover - rdata is in the test extra
        raise ConversionError(f"{path}: reading .rda files needs the 'rdata' package (pip install rdata)") from exc
    if not path.is_file():
        raise ConversionError(f"{path}: file not found")
    try:
        objects = rdata.read_rda(str(path))
    except Exception as exc:  # rdata raises several types for corrupt files
        raise ConversionError(f"{path}: not a readable R data file ({type(exc).__name__}: {exc})") from exc
    out = {}
    for key, value in objects.items():
        if not isinstance(value, pd.DataFrame):
            raise ConversionError(f"{path}: object {key!r} is a {type(value).__name__}, not a data frame")
        out[key] = value
    return out


def _check_frame(frame: pd.DataFrame, where: str) -> pd.DataFrame:
    missing = [c for c in (POSITION, LENGTH, *CHEVRON_COLUMNS) if c not in frame.columns]
    if missing:
        raise ConversionError(f"{where}: missing column(s) {missing}; have {list(frame.columns)}")
    pos = pd.to_numeric(frame[POSITION], errors="coerce")
    if pos.isna().any() or (pos != pos.round()).any():
        bad = frame.index[pos.isna() | (pos != pos.round())][0]
        raise ConversionError(f"{where}: row {bad!r}: {POSITION} {frame.loc[bad, POSITION]} is not a whole number")
    frame = frame.assign(**{POSITION: pos.astype(int)}).reset_index(drop=True)
    steps = frame[POSITION].diff().dropna()
    if not (steps == 1).all():
        i = int(steps.index[steps != 1][0])
        raise ConversionError(f"{where}: vertebra positions are not consecutive ({frame[POSITION].iloc[i - 1]} "
                              f"then {frame[POSITION].iloc[i]})")
    return frame


def cross_check_dolphin_txt(frame: pd.DataFrame, txt: Path) -> None:
    """``Dolphin.txt`` and ``dolphin.rda`` must hold the same positions, ``Lc``, ``Hch`` and ``Wch``."""
    table = pd.read_csv(txt, sep="\t")
    cols = [POSITION, LENGTH, *CHEVRON_COLUMNS]
    missing = [c for c in cols if c not in table.columns]
    if missing:
        raise ConversionError(f"{txt}: missing column(s) {missing}")
    a = frame[cols].reset_index(drop=True).astype(float)
    b = table[cols].reset_index(drop=True).astype(float)
    if a.shape != b.shape or not (a - b).abs().max().max() < 1e-12:
        raise ConversionError(f"{txt}: differs from dolphin.rda in {cols}; the two copies must agree")


def read_series(folder: Path) -> tuple[list[Series], dict]:
    """Read every specimen and the documentation facts from the raw folder.

    Returns
    -------
    (list of Series, dict)
        The series (dolphin first, then porpoise1..3) and ``facts``:
        ``reference``, ``documented_ca1`` (dolphin), ``commit`` (or None),
        ``hashes`` ({file: sha256}).
    """
    folder = Path(folder)
    texts = {n: _read(folder / n) for n in ("dolphin.Rd", "porpoise.Rd", "MorphoRegions_vignette.Rmd", "README.md")}
    d_species, d_specimen = parse_dolphin_rd(texts["dolphin.Rd"], str(folder / "dolphin.Rd"))
    p_species, p_specimens = parse_porpoise_rd(texts["porpoise.Rd"], str(folder / "porpoise.Rd"))
    facts = {
        "reference": parse_reference(texts["porpoise.Rd"], str(folder / "porpoise.Rd")),
        "documented_ca1": parse_documented_boundary(texts["MorphoRegions_vignette.Rmd"],
                                                    str(folder / "MorphoRegions_vignette.Rmd")),
        "commit": parse_commit(texts["README.md"]),
    }
    dolphin = read_rda(folder / "dolphin.rda")
    if "dolphin" not in dolphin:
        raise ConversionError(f"{folder / 'dolphin.rda'}: no object 'dolphin' (has {list(dolphin)})")
    d_frame = _check_frame(dolphin["dolphin"], f"{folder / 'dolphin.rda'} object 'dolphin'")
    cross_check_dolphin_txt(d_frame, folder / "Dolphin.txt")
    series = [Series("dolphin", "dolphin.rda", d_specimen, d_species, d_frame)]
    porpoise = read_rda(folder / "porpoise.rda")
    for obj in sorted(p_specimens):
        if obj not in porpoise:
            raise ConversionError(f"{folder / 'porpoise.rda'}: no object {obj!r} (has {list(porpoise)})")
        frame = _check_frame(porpoise[obj], f"{folder / 'porpoise.rda'} object {obj!r}")
        series.append(Series(obj, "porpoise.rda", p_specimens[obj], p_species, frame))
    facts["hashes"] = {n: sha256(folder / n) for n in INPUT_FILES}
    return series, facts


def first_chevron_position(frame: pd.DataFrame, where: str = "series") -> int:
    """MorphoRegions position of the first vertebra with ``Hch > 0`` or ``Wch > 0``."""
    chevron = (frame[list(CHEVRON_COLUMNS)].fillna(0) > 0).any(axis=1)
    if not chevron.any():
        raise ConversionError(f"{where}: no vertebra has a chevron measurement ({', '.join(CHEVRON_COLUMNS)} > 0)")
    return int(frame.loc[chevron.idxmax(), POSITION])


def caudal_series(s: Series, documented_ca1: int | None) -> Caudal:
    """Cut the caudal series (Ca1 .. last measured) out of one specimen's column.

    ``documented_ca1`` is the documented Ca1 position (the dolphin) or ``None``
    (the porpoises: the chevron rule is then an inference).
    """
    where = f"{s.file} object {s.dataset!r} ({s.specimen})"
    ca1 = first_chevron_position(s.frame, where)
    if documented_ca1 is not None and ca1 != documented_ca1:
        raise ConversionError(f"{where}: the chevron rule gives Ca1 = vertebra {ca1} but the documented "
                              f"lumbo-caudal boundary gives {documented_ca1}")
    tail = s.frame[s.frame[POSITION] >= ca1]
    lengths = pd.to_numeric(tail[LENGTH], errors="coerce")
    bad = tail[lengths.isna() | ~(lengths > 0)]
    if len(bad):
        raise ConversionError(f"{where}: vertebra {int(bad[POSITION].iloc[0])}: centrum length {LENGTH} "
                              f"{bad[LENGTH].iloc[0]} is not a positive number")
    if documented_ca1 is not None:
        rule = (f"documented: lumbo-caudal transition between vertebrae {ca1 - 1} and {ca1} (package vignette); "
                f"the chevron rule gives the same vertebra")
    else:
        rule = (f"INFERRED (boundary not documented): first vertebra with a chevron measurement is "
                f"vertebra {ca1}")
    return Caudal(s, ca1, documented_ca1 is not None, rule, tuple(float(x) for x in lengths),
                  tuple(int(p) for p in tail[POSITION]))


def convert(folder: Path) -> tuple[pd.DataFrame, list[Caudal], dict]:
    """Read the raw folder; return the workbook rows, the caudal series and the facts."""
    series, facts = read_series(folder)
    caudals = [caudal_series(s, facts["documented_ca1"] if s.dataset == "dolphin" else None) for s in series]
    cite = short_citation(facts["reference"])
    rows = []
    for c in caudals:
        s = c.series
        source = f"{cite}; R package MorphoRegions, dataset {s.dataset!r} ({s.file}), column {LENGTH} (centrum length)"
        for k, (pos, L) in enumerate(zip(c.positions, c.lengths_cm), start=1):
            note = f"MorphoRegions vertebra {pos}"
            if k == 1:
                note += "; Ca1 " + ("documented (lumbo-caudal transition)" if c.documented
                                    else "INFERRED: first vertebra with a chevron")
            rows.append({"specimen": s.specimen, "species": s.species, "group": GROUP,
                         "family": FAMILIES.get(s.species.split()[0]), "vertebra": f"Ca{k}",
                         "length_cm": L, "source": source, "notes": note})
    return pd.DataFrame(rows, columns=list(WORKBOOK_COLUMNS)), caudals, facts


def short_citation(reference: str) -> str:
    """``"Gillet et al. 2022, Journal of Mammalian Evolution 29(4):931-946"`` from the full reference."""
    m = re.match(r"\s*([A-Z][\w-]+),.*?\((\d{4})\)\.\s*.*?\.\s*([A-Z][^,]+),\s*(\d+)\((\d+)\),\s*([\d-]+)", reference)
    if not m:
        raise ConversionError(f"porpoise.Rd: cannot shorten the reference {reference!r}")
    return f"{m.group(1)} et al. {m.group(2)}, {m.group(3)} {m.group(4)}({m.group(5)}):{m.group(6)}"


def readme_rows(caudals: list[Caudal], facts: dict) -> list[list]:
    """The README sheet: what the data are, where from, units, Ca1, one row per specimen."""
    dolphin = [c for c in caudals if c.documented]
    porpoises = [c for c in caudals if not c.documented]

    def median(cs):
        values = sorted(x for c in cs for x in c.lengths_cm)
        n = len(values)
        return values[n // 2] if n % 2 else 0.5 * (values[n // 2 - 1] + values[n // 2])

    commit = f" at commit {facts['commit']}" if facts.get("commit") else ""
    n_vert = sum(len(c.lengths_cm) for c in caudals)
    rows = [
        ["REAL MEASUREMENTS: caudal centrum lengths of four delphinoids (published data, not synthetic)"],
        [f"{len(caudals)} specimens, {n_vert} caudal vertebrae. Sheet '{DATA_SHEET}': long layout, one row per "
         "caudal vertebra (Ca1 first)."],
        [""],
        ["Source of the measurements", facts["reference"]],
        ["Dataset", "R package MorphoRegions (A. Gillet, K. Jones, N. Greifer, S. Pierce), datasets 'dolphin' and "
         f"'porpoise' (repository AaGillet/MorphoRegions{commit}); the raw files were copied unchanged and "
         "converted by tools/morphoregions_to_workbook.py. The package's code is GPL >= 2; only the published "
         "measurements (facts) are used here, with this citation. Cite the paper when you use these numbers."],
        ["Measurement used", f"{LENGTH} = centrum length. The other 15 measurements of the dataset are not copied."],
        ["Units", "length_cm: centimetres, the numbers exactly as published (tailmorph converts them to mm when "
         "reading). Dolphin: cm per the package vignette (centrum lengths plotted with 'scale in cm'). Porpoises: "
         "the unit is NOT documented; cm is ASSUMED because their centrum lengths are of the dolphin's size "
         f"(median caudal {LENGTH}: dolphin {median(dolphin):.3g}, porpoises {median(porpoises):.3g})."],
        ["Vertebra numbering", "MorphoRegions numbers the column from the first vertebra (the cervicals, 1-7, are "
         "not measured; the datasets start at vertebra 8). Here Ca1 is the first caudal vertebra and CaK the K-th; "
         "the 'notes' column keeps each row's MorphoRegions vertebra number."],
        ["How Ca1 was identified", f"Rule for every specimen: {CA1_RULE}; chevrons mark the caudal vertebrae of "
         "cetaceans. Dolphin: the lumbo-caudal transition is documented in the package vignette (between vertebrae "
         f"{dolphin[0].ca1_position - 1} and {dolphin[0].ca1_position}), and the rule gives the same vertebra "
         "(checked by the script). Porpoises: the boundary is NOT documented; their Ca1 is an INFERENCE from the "
         "chevron rule."],
        ["Distal end", "The caudal series runs from Ca1 to the last vertebra in the dataset. Whether that is the last "
         "vertebra of the animal is not stated by the package; very small terminal vertebrae may be missing."],
        ["Group", f"'{GROUP}': swimming tails, neither inertial manoeuvrers nor mouse-like non-specialists. tailmorph "
         "loads them, computes their metrics and plots them, and its two-group comparison leaves them out with a "
         "note."],
        ["Input files (SHA-256)", "; ".join(f"{n} {h[:16]}" for n, h in facts["hashes"].items())],
        [""],
        ["specimen", "species", "dataset object", "vertebrae in dataset", "Ca1 = MorphoRegions vertebra",
         "how Ca1 was identified", "caudal vertebrae", f"Ca1 {LENGTH} (cm)"],
    ]
    for c in caudals:
        f = c.series.frame[POSITION]
        rows.append([c.series.specimen, c.series.species, f"{c.series.dataset} ({c.series.file})",
                     f"{int(f.min())}-{int(f.max())}", c.ca1_position, c.rule_text, len(c.lengths_cm),
                     c.lengths_cm[0]])
    return rows


def write_workbook(rows: pd.DataFrame, caudals: list[Caudal], facts: dict, path: Path) -> Path:
    """Write the README sheet and the long ``measurements`` sheet."""
    import openpyxl
    from openpyxl.styles import Font

    wb = openpyxl.Workbook()
    readme = wb.active
    readme.title = "README"
    for r in readme_rows(caudals, facts):
        readme.append(r)
    readme["A1"].font = Font(bold=True, size=14, color="1E7B34")
    readme.column_dimensions["A"].width = 26
    readme.column_dimensions["B"].width = 120
    ws = wb.create_sheet(DATA_SHEET)
    ws.append(list(WORKBOOK_COLUMNS))
    for cell in ws[1]:
        cell.font = Font(bold=True)
    for rec in rows.itertuples(index=False):
        ws.append([None if isinstance(v, float) and math.isnan(v) else v for v in rec])
    ws.freeze_panes = "A2"
    from tailmorph.specimens.template import save_workbook

    return save_workbook(wb, path, "tools/morphoregions_to_workbook.py",
                         "REAL example: caudal centrum lengths of four delphinoids (Gillet et al. 2022)")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Convert the MorphoRegions dolphin/porpoise datasets into the real example workbook.")
    p.add_argument("--input", type=Path, required=True, help="folder with the raw MorphoRegions files")
    p.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, help=f"workbook to write (default {DEFAULT_OUTPUT})")
    args = p.parse_args(argv)
    try:
        rows, caudals, facts = convert(args.input)
    except ConversionError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    out = write_workbook(rows, caudals, facts, args.output)
    for c in caudals:
        print(f"{c.series.specimen:<12} {c.series.species:<22} Ca1 = vertebra {c.ca1_position} "
              f"({'documented' if c.documented else 'inferred'}), {len(c.lengths_cm)} caudal vertebrae")
    print(f"wrote {out} ({len(rows)} rows); now run: python tools/sync_package_data.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
