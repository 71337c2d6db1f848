"""Write the blank specimen template workbook (``data/specimens/template.xlsx``).

The installed package ships a copy (``tailmorph/data/specimens/template.xlsx``,
:func:`tailmorph.specimens.example_path` ``("template")``), made by
``tools/sync_package_data.py``; ``tailmorph specimens template OUT.xlsx`` writes a fresh one.
"""

from __future__ import annotations

import datetime as _dt
from pathlib import Path

from .read.columns import HEADER_ALIASES
from .read.plausibility import BOUNDS
from .read.units import ACCEPTED
from .schema import ALL_GROUPS, GROUP_ALIASES, GROUP_DESCRIPTIONS, GROUPS, OTHER_GROUPS

#: Sheet names of the template.
LONG_SHEET, PER_SPECIMEN_SHEET, WIDE_SHEET, META_SHEET, GROUPS_SHEET = (
    "long", "per_specimen", "wide", "wide_metadata", "allowed_groups")
LONG_HEADER = ("specimen", "species", "group", "family", "vertebra", "length_mm", "source", "notes")
META_HEADER = ("specimen", "species", "group", "family", "source", "notes")
#: Number of vertebra rows prefilled in the wide sheet.
WIDE_ROWS = 50
#: Number of vertebra columns (Ca1..) prefilled in the one-row-per-specimen sheet.
PER_SPECIMEN_COLUMNS = 40
PER_SPECIMEN_HEADER = ("specimen", "species", "group", "family", "unit", "source", "notes") + tuple(
    f"Ca{i}" for i in range(1, PER_SPECIMEN_COLUMNS + 1))

#: (column, required?, meaning) for the README sheet.
COLUMN_DOCS = (
    ("specimen", "required", "Specimen id: the museum catalogue number (e.g. 'MVZ 123456'). The same id on every "
     "row of that specimen; merged cells are fine."),
    ("species", "required", "Species name. Must be the same on every row of a specimen."),
    ("group", "optional", "Group label: any label (e.g. 'arboreal'); the built-in labels and their aliases (sheet "
     "'allowed_groups') are recognised. Without groups everything works except the group tests: two groups are "
     "compared by Welch's t-test, more by one-way ANOVA and Kruskal-Wallis."),
    ("family", "optional", "Family (e.g. Muridae)."),
    ("vertebra", "required", "Caudal vertebra number: Ca1, Ca2, ... or 1, 2, ... Ca1 is the first free vertebra "
     "distal to the sacrum. Each number once per specimen, no gaps, rows in any order."),
    ("length_mm", "required", "Centrum length: most proximal to most distal point of the centrum near the "
     "mid-sagittal plane, epiphyses included (digital calipers). A number > 0. The unit goes in the header "
     f"('length_mm', 'length (cm)', 'length_m') or in a 'unit' column ({ACCEPTED}); cm and m are converted to mm. "
     "Without any unit the file's unit is inferred from the magnitudes (mm when plausible), with a warning."),
    ("source", "optional", "Where the measurements come from (collection, person, publication)."),
    ("notes", "optional", "Free text (e.g. 'epiphysis damaged')."),
    ("unit", "optional", f"Instead of a unit in the length header: {ACCEPTED} on each row."),
)


def _plausibility_text() -> str:
    b = BOUNDS
    return (f"Plausibility (errors): every specimen must look like a mammal's caudal series: each centrum "
            f"{b.min_centrum_mm:g}-{b.max_centrum_mm:g} mm, the longest at least {b.min_longest_mm:g} mm, the centra "
            f"adding up to {b.min_total_mm:g} mm-{b.max_total_mm / 1000:g} m. A specimen in metres or cm under an mm "
            "header is refused with the fix ('values look like metres: use unit m or multiply them by 1000'). For real "
            "outliers or partial series: tailmorph specimens check --allow-implausible (Python: "
            "allow_implausible=True).")



def _readme_rows() -> list[list[str]]:
    rows = [
        ["tailmorph specimen template"],
        ["Fill in ONE of the three layouts (or several, for different specimens), then run:  "
         "tailmorph specimens check <file>.xlsx"],
        [""],
        ["Layout 1 — sheet 'long': one row per vertebra."],
        ["Layout 2 — sheet 'per_specimen': one row per specimen; columns specimen, species, group (optional), "
         "unit (optional) and one column per vertebra, Ca1, Ca2, ... (the header gives the vertebra number; also "
         "accepted: 'Ca 1', 'Ca_01', 'Cd1', 'caudal 1', and C1, C2, ... when no header names another region). "
         "Leave the cells after a specimen's last vertebra empty."],
        ["Layout 3 — sheets 'wide' + 'wide_metadata': vertebrae as rows, one column per specimen (header = "
         "specimen id, optionally with a unit: 'MVZ 1234 (cm)'); row 2 ('unit') gives each column's unit; "
         "leave cells below the last vertebra empty. 'wide_metadata' gives each specimen's species, group, "
         "family and source."],
        ["Other sheets, several tables per sheet (a new header row starts a new table), and .csv files work "
         "too. Sheets named README, about, instructions or allowed_groups are never read as data."],
        [""],
        ["Column", "Required", "Meaning", "Accepted header names (case, spaces, '_' and '-' ignored)"],
    ]
    for col, req, meaning in COLUMN_DOCS:
        key = "length" if col == "length_mm" else col
        rows.append([col, req, meaning, ", ".join(HEADER_ALIASES[key])])
    rows += [
        [""],
        ["Group labels", "", "Meaning", "Accepted spellings"],
    ]
    for g in ALL_GROUPS:
        rows.append([g, "", GROUP_DESCRIPTIONS[g], ", ".join(GROUP_ALIASES[g])])
    rows += [
        ["Any other label is accepted as written (labels differing only in case or spaces are one group)."],
        [f"By default the group comparison (Welch's t-test) compares {GROUPS[0]} with {GROUPS[1]}; specimens in "
         f"{', '.join(OTHER_GROUPS)} are loaded, measured and plotted, and the comparison says how many it left out. "
         "Choose any two labels with --groups A,B (Python: compare_groups(metrics, groups=(A, B))); more than two "
         "labels get one-way ANOVA and Kruskal-Wallis (compare_many_groups)."],
        [""],
        [_plausibility_text()],
        [""],
        ["Errors (fix them; nothing is loaded until they are fixed): missing required column; empty or non-numeric "
         "length; length <= 0; vertebra number given twice or skipped; no Ca1; implausible magnitudes (above); "
         "species or group that disagrees between rows; empty sheet; an empty, unreadable, non-spreadsheet, legacy "
         ".xls or password-protected file. Every error names file, sheet, row and column."],
        ["Warnings (values are kept as written): a vertebra more than 1.5x longer, or shorter, than both neighbours; "
         "Ca1 more than 2x longer or shorter than Ca2; no unit declared (the unit read is said); a specimen without "
         "a group while others have one; a CSV file that is not UTF-8; hidden sheets."],
        [""],
        ["Example (long layout; made-up numbers, for format only):"],
        ["MVZ 123456 | Genus species | non_specialist | Muridae | Ca1 | 2.31 | my measurements 2025 |"],
        ["MVZ 123456 | Genus species | non_specialist | Muridae | Ca2 | 2.80 | my measurements 2025 |"],
        ["Example (one row per specimen; made-up numbers): specimen | species | group | family | unit | source | "
         "notes | Ca1 | Ca2 | Ca3 | ..."],
        ["MVZ 123457 | Genus species | arboreal | Sciuridae | mm | my measurements 2025 | | 3.10 | 3.42 | 4.05 | ..."],
    ]
    return rows


def save_workbook(wb, path: str | Path, creator: str, title: str | None = None) -> Path:
    """Save an openpyxl workbook reproducibly: fixed creation/modification times, the writer named.

    Every shipped workbook goes through here, so regenerating one changes its bytes only when
    its content changes. Creates the parent folder.
    """
    fixed = _dt.datetime(2000, 1, 1)
    wb.properties.creator = creator
    if title is not None:
        wb.properties.title = title
    wb.properties.created = fixed
    wb.properties.modified = fixed
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    wb.save(path)
    return path


def _sheet(wb, title: str, rows, freeze: str | None = None, dropdown=None):
    """Add sheet ``title`` holding ``rows`` (the first one, the header, in bold), panes frozen at cell ``freeze``
    and the data validation ``dropdown`` (:func:`_group_dropdown`), if given."""
    from openpyxl.styles import Font

    ws = wb.create_sheet(title)
    for row in rows:
        ws.append(list(row))
    for cell in ws[1]:
        cell.font = Font(bold=True)
    if freeze is not None:
        ws.freeze_panes = freeze
    if dropdown is not None:
        ws.add_data_validation(dropdown)
    return ws


def _group_dropdown(groups_list: str, cells: str):
    """A drop-down offering the built-in group labels that accepts any other label (no error on free text)."""
    from openpyxl.worksheet.datavalidation import DataValidation

    dv = DataValidation(type="list", formula1=groups_list, allow_blank=True, showErrorMessage=False)
    dv.prompt, dv.promptTitle = "Built-in labels, or type any label", "Group (optional)"
    dv.showInputMessage = True
    dv.add(cells)
    return dv


def write_template(path: str | Path) -> Path:
    """Write the blank template workbook.

    Sheets: ``README`` (every column, units, plausibility bounds, rules), ``long``
    (long layout header, a drop-down of the built-in labels on ``group`` that
    accepts any label), ``per_specimen`` (one row per specimen, columns Ca1..Ca40),
    ``wide`` (vertebra column Ca1..Ca50, placeholder specimen columns and a ``unit``
    row), ``wide_metadata`` and ``allowed_groups`` (the built-in group labels and
    their aliases).

    Parameters
    ----------
    path : str or Path
        Output ``.xlsx``.

    Returns
    -------
    Path
        The written file.
    """
    import openpyxl
    from openpyxl.styles import Font

    bold = Font(bold=True)
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "README"
    readme = _readme_rows()
    for row in readme:
        ws.append(row)
    ws["A1"].font = Font(bold=True, size=14)
    for cell in ws[next(i for i, row in enumerate(readme, start=1) if row[:1] == ["Column"])]:
        cell.font = bold
    ws.column_dimensions["A"].width = 22
    ws.column_dimensions["C"].width = 100
    ws.column_dimensions["D"].width = 60

    groups_list = f'"{",".join(ALL_GROUPS)}"'

    _sheet(wb, LONG_SHEET, [LONG_HEADER], "A2", _group_dropdown(groups_list, "C2:C5000"))
    _sheet(wb, PER_SPECIMEN_SHEET, [PER_SPECIMEN_HEADER], "C2", _group_dropdown(groups_list, "C2:C1000"))
    wide = [["vertebra", "SPECIMEN_ID_1", "SPECIMEN_ID_2", "SPECIMEN_ID_3"], ["unit", "mm", "mm", "mm"]]
    _sheet(wb, WIDE_SHEET, wide + [[f"Ca{i}"] for i in range(1, WIDE_ROWS + 1)], "B3")
    _sheet(wb, META_SHEET, [META_HEADER], None, _group_dropdown(groups_list, "C2:C1000"))
    _sheet(wb, GROUPS_SHEET, [["label", "accepted spellings", "meaning"]]
           + [[g, ", ".join(GROUP_ALIASES[g]), GROUP_DESCRIPTIONS[g]] for g in ALL_GROUPS])

    return save_workbook(wb, path, "tailmorph.specimens.template")
