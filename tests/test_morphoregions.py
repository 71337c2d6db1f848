"""The REAL example (Gillet et al. 2022 via MorphoRegions) and the script that converts it (README, "Example data").

Tests on the shipped workbook always run. Tests that re-run the conversion need
the raw MorphoRegions files, which are not part of the repository: set
``TAILMORPH_MORPHOREGIONS_DIR`` to the folder holding them; without it those
tests are skipped, saying so. Expected values come from the raw ``.rda`` files (read here
with ``rdata``, independently of the script) or from the shipped workbook,
never typed in.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import openpyxl
import pandas as pd
import pytest

from tailmorph.specimens import AQUATIC, check_specimens, lengths_of, load_specimens, specimen_metrics
from tailmorph.specimens.examples import DEMO_REAL_SPECIMEN, example_path

from _tools import load_tool

REPO = Path(__file__).resolve().parents[1]
RAW = Path(os.environ.get("TAILMORPH_MORPHOREGIONS_DIR", "/nonexistent-morphoregions"))
SHIPPED = REPO / "data" / "specimens" / "real_example_delphinoids_gillet2022.xlsx"
needs_raw = pytest.mark.skipif(not (RAW / "porpoise.rda").is_file(), reason="set TAILMORPH_MORPHOREGIONS_DIR to the raw MorphoRegions files to re-run the conversion")


tool = load_tool("morphoregions_to_workbook")


def _readme(path):
    wb = openpyxl.load_workbook(path, read_only=True)
    rows = [[v for v in r] for r in wb["README"].iter_rows(values_only=True)]
    wb.close()
    return rows


def _readme_specimen_table(path) -> pd.DataFrame:
    rows = _readme(path)
    start = next(i for i, r in enumerate(rows) if r and r[0] == "specimen")
    header = rows[start]
    body = [r for r in rows[start + 1:] if r and r[0]]
    return pd.DataFrame(body, columns=header)


def test_shipped_real_example_is_package_data_and_loads_with_zero_errors():
    path = example_path("real")
    assert path.read_bytes() == SHIPPED.read_bytes()  # the packaged copy is the repository's file
    report = check_specimens(path)
    assert report.ok and not report.errors and not report.warnings, report.format()
    df = load_specimens(path)
    assert not df.attrs["synthetic"]
    assert set(df.group) == {AQUATIC}
    assert df.source.str.contains("Gillet et al. 2022").all() and df.source.str.contains("MorphoRegions").all()
    # Counts agree with the README sheet's specimen table (written by the script from the raw files).
    table = _readme_specimen_table(path)
    assert report.n_specimens == len(table) == df.specimen.nunique()
    per_specimen = df.groupby("specimen", sort=False).vertebra.max()
    assert per_specimen.to_dict() == dict(zip(table["specimen"], table["caudal vertebrae"]))
    assert report.n_vertebrae == int(table["caudal vertebrae"].sum())
    # The published numbers are cm; tailmorph reads mm.
    ca1_cm = dict(zip(table["specimen"], table["Ca1 Lc (cm)"]))
    for spec, L in ca1_cm.items():
        assert lengths_of(df, spec)[0] == pytest.approx(10 * L)
    metrics = specimen_metrics(df)
    assert metrics.n_vertebrae.tolist() == per_specimen.tolist() and metrics.max_neighbour_diff.notna().all()


def test_readme_sheet_cites_the_sources_and_states_units_and_the_ca1_rule():
    text = " ".join(str(v) for r in _readme(SHIPPED) for v in r if v)
    for needle in ("REAL MEASUREMENTS", "Gillet", "2022", "Journal of Mammalian Evolution", "931-946", "MorphoRegions",
                   "centimetres", "NOT documented", "ASSUMED", tool.CA1_RULE, "INFERENCE", "aquatic", "leaves them out"):
        assert needle in text, needle
    table = _readme_specimen_table(SHIPPED)
    documented = table[table["how Ca1 was identified"].str.startswith("documented")]
    inferred = table[table["how Ca1 was identified"].str.startswith("INFERRED")]
    assert documented.species.unique().tolist() == ["Platanista gangetica"]
    assert inferred.species.unique().tolist() == ["Phocoena phocoena"] and len(documented) + len(inferred) == len(table)
    df = load_specimens(SHIPPED)
    ca1_notes = df[df.vertebra == 1].set_index("specimen").notes
    assert ca1_notes[inferred.specimen].str.contains("INFERRED").all()
    assert ca1_notes[documented.specimen].str.contains("documented").all()
    assert DEMO_REAL_SPECIMEN in documented.specimen.tolist()  # the demo predicts the documented series


@needs_raw
def test_conversion_reproduces_the_shipped_workbook(tmp_path):
    out = tmp_path / "again.xlsx"
    assert tool.main(["--input", str(RAW), "-o", str(out)]) == 0
    cols = ["specimen", "species", "group", "family", "vertebra", "length_mm", "source", "notes", "sheet", "row", "column"]
    pd.testing.assert_frame_equal(load_specimens(out)[cols], load_specimens(SHIPPED)[cols])
    assert _readme(out) == _readme(SHIPPED)


@needs_raw
def test_lengths_and_ca1_match_the_raw_rda_files_read_independently():
    import rdata

    dolphin = rdata.read_rda(str(RAW / "dolphin.rda"))["dolphin"]
    porpoise = rdata.read_rda(str(RAW / "porpoise.rda"))
    vignette = (RAW / "MorphoRegions_vignette.Rmd").read_text()
    documented = tool.parse_documented_boundary(vignette)
    assert f"{documented - 1}-{documented}" in vignette
    df = load_specimens(SHIPPED)
    table = _readme_specimen_table(SHIPPED).set_index("dataset object")
    frames = {"dolphin (dolphin.rda)": dolphin, **{f"{k} (porpoise.rda)": v for k, v in porpoise.items()}}
    assert set(frames) == set(table.index)
    for label, frame in frames.items():
        chevron = (frame[["Hch", "Wch"]].fillna(0) > 0).any(axis=1)
        ca1 = int(frame.loc[chevron.idxmax(), "Vertebra"])
        if label.startswith("dolphin"):
            assert ca1 == documented  # the rule reproduces the documented lumbo-caudal boundary
        assert table.loc[label, "Ca1 = MorphoRegions vertebra"] == ca1
        expected_mm = 10 * frame.loc[frame["Vertebra"] >= ca1, "Lc"].to_numpy(dtype=float)
        np.testing.assert_allclose(lengths_of(df, table.loc[label, "specimen"]), expected_mm, rtol=0, atol=1e-12)


@needs_raw
def test_dolphin_txt_and_rda_agree_and_a_disagreement_is_refused(tmp_path):
    series, facts = tool.read_series(RAW)
    assert facts["hashes"]["dolphin.rda"] == tool.sha256(RAW / "dolphin.rda")
    bad = tmp_path / "raw"
    shutil.copytree(RAW, bad)
    (bad / "Dolphin.txt").chmod(0o644)
    text = (bad / "Dolphin.txt").read_text().splitlines()
    fields = text[1].split("\t")
    fields[2] = str(float(fields[2]) + 1)  # row 1's Lc
    text[1] = "\t".join(fields)
    (bad / "Dolphin.txt").write_text("\n".join(text) + "\n")
    with pytest.raises(tool.ConversionError, match="Dolphin.txt.*differs from dolphin.rda"):
        tool.read_series(bad)


def _frame(positions, lc, hch, wch=None):
    return pd.DataFrame({"Vertebra": positions, "Lc": lc, "Hch": hch, "Wch": wch if wch is not None else [0.0] * len(positions)})


def test_ca1_rule_on_small_series():
    s = tool.Series("x", "x.rda", "ZZ 1", "Genus species", _frame([8, 9, 10, 11], [1.0, 1.2, 1.1, 0.9], [0, 0, 0.5, 0.4]))
    c = tool.caudal_series(s, documented_ca1=None)
    assert c.ca1_position == 10 and c.lengths_cm == (1.1, 0.9) and c.positions == (10, 11) and not c.documented
    assert "INFERRED" in c.rule_text
    # Wch alone also marks a chevron; NaN counts as no measurement.
    f = _frame([1, 2, 3], [1.0, 1.0, 1.0], [np.nan, 0, 0], [0, 0.3, 0])
    assert tool.first_chevron_position(f) == 2
    assert tool.caudal_series(tool.Series("d", "d.rda", "ZZ 2", "G s", f), documented_ca1=2).documented
    with pytest.raises(tool.ConversionError, match="chevron rule gives Ca1 = vertebra 2 but the documented"):
        tool.caudal_series(tool.Series("d", "d.rda", "ZZ 2", "G s", f), documented_ca1=3)
    with pytest.raises(tool.ConversionError, match="x.rda object 'x' \\(ZZ 3\\): no vertebra has a chevron"):
        tool.caudal_series(tool.Series("x", "x.rda", "ZZ 3", "G s", _frame([1, 2], [1.0, 1.0], [0, 0])), None)
    with pytest.raises(tool.ConversionError, match="vertebra 3: centrum length Lc -1.0 is not a positive number"):
        tool.caudal_series(tool.Series("x", "x.rda", "ZZ 4", "G s", _frame([1, 2, 3], [1.0, 1.0, -1.0], [0, 1, 1])), None)


def test_frame_checks_name_the_object():
    with pytest.raises(tool.ConversionError, match="obj: missing column\\(s\\) \\['Hch'\\]"):
        tool._check_frame(pd.DataFrame({"Vertebra": [1], "Lc": [1.0], "Wch": [0.0]}), "obj")
    with pytest.raises(tool.ConversionError, match="obj: vertebra positions are not consecutive \\(2 then 4\\)"):
        tool._check_frame(_frame([1, 2, 4], [1.0] * 3, [0] * 3), "obj")
    with pytest.raises(tool.ConversionError, match="obj: row 1: Vertebra 2.5 is not a whole number"):
        tool._check_frame(_frame([1, 2.5], [1.0] * 2, [0] * 2), "obj")


def test_text_parsers_and_their_errors():
    assert tool.parse_dolphin_rd("Linear and angular measurements from Platanista gangetica SMNS 45653\n") == (
        "Platanista gangetica", "SMNS 45653")
    species, objs = tool.parse_porpoise_rd(
        "measurements from Phocoena phocoena NRM 815072 (\\code{porpoise1}), and NRM 855083 (\\code{porpoise3}).")
    assert species == "Phocoena phocoena" and objs == {"porpoise1": "NRM 815072", "porpoise3": "NRM 855083"}
    assert tool.short_citation("Gillet, A., Frederich, B., Pierce, S. E., & Parmentier, E. (2022). Iterative habitat "
                               "transitions are associated with morphological convergence of the backbone in delphinoids. "
                               "Journal of Mammalian Evolution, 29(4), 931-946.") == (
        "Gillet et al. 2022, Journal of Mammalian Evolution 29(4):931-946")
    with pytest.raises(tool.ConversionError, match="dolphin.Rd: no 'measurements from"):
        tool.parse_dolphin_rd("nothing here")
    with pytest.raises(tool.ConversionError, match="vignette.Rmd: the sentence giving the dolphin's lumbo-caudal"):
        tool.parse_documented_boundary("no boundary", "vignette.Rmd")


def test_missing_or_corrupt_raw_files_are_errors_naming_the_file(tmp_path, capsys):
    assert tool.main(["--input", str(tmp_path / "nowhere"), "-o", str(tmp_path / "o.xlsx")]) == 1
    assert "nowhere/dolphin.Rd: file not found" in capsys.readouterr().err
    assert not (tmp_path / "o.xlsx").exists()
    bad = tmp_path / "corrupt.rda"
    bad.write_bytes(b"not an R file")
    with pytest.raises(tool.ConversionError, match="corrupt.rda: not a readable R data file"):
        tool.read_rda(bad)
