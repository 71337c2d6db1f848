"""The specimen files shipped inside the package, located through :mod:`importlib.resources`.

Every file is package data (``tailmorph/data/specimens/``), so it is found the
same way in a source checkout, an editable install and an installed wheel; no
path relative to the working directory or the repository is used. The
editable sources are ``data/specimens/`` in the repository;
``tools/sync_package_data.py`` copies them here (tested).

========================  ===========================================  =========
name                      file                                         data
========================  ===========================================  =========
``template``              ``template.xlsx``                            blank
``synthetic``             ``synthetic_example_specimens.xlsx``         SYNTHETIC
``real``                  ``real_example_delphinoids_gillet2022.xlsx``  real
========================  ===========================================  =========

``real`` holds published measurements: the caudal centrum lengths of one
South Asian river dolphin (*Platanista gangetica* SMNS 45653) and three harbour
porpoises (*Phocoena phocoena* NRM 815072, 835011, 855083) from Gillet et al.
(2022) *J. Mammal. Evol.* 29:931–946, as distributed in the R package
MorphoRegions (written by ``tools/morphoregions_to_workbook.py``; its README
sheet states units and how Ca1 was identified).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

#: Package-data folder of the shipped specimen files (inside the ``tailmorph`` package).
PACKAGE_FOLDER = ("data", "specimens")


@dataclass(frozen=True)
class Example:
    """One shipped specimen file."""

    name: str
    filename: str
    kind: str  # "blank", "SYNTHETIC" or "real"
    description: str


EXAMPLES: dict[str, Example] = {
    e.name: e
    for e in (
        Example("template", "template.xlsx", "blank",
                "blank template: both layouts, every column explained (fill it in, then 'tailmorph specimens check')"),
        Example("synthetic", "synthetic_example_specimens.xlsx", "SYNTHETIC",
                "19 generated specimens (tailmorph.specimens.synthetic, seed 19): not measurements"),
        Example("real", "real_example_delphinoids_gillet2022.xlsx", "real",
                "published caudal centrum lengths of 1 river dolphin and 3 harbour porpoises "
                "(Gillet et al. 2022, J Mammal Evol 29:931-946; R package MorphoRegions)"),
    )
}

#: The files the reports use by default: synthetic and real, side by side.
DEFAULT_REPORT_EXAMPLES = ("synthetic", "real")
#: The real series the demo predicts (its Ca1 is documented, not inferred).
DEMO_REAL_SPECIMEN = "SMNS 45653"


def example_path(name: str) -> Path:
    """Path of a shipped specimen file.

    Parameters
    ----------
    name : {"template", "synthetic", "real"}
        See :data:`EXAMPLES`.

    Returns
    -------
    Path
        An existing file inside the installed package.

    Raises
    ------
    KeyError
        For an unknown name (the message lists the known ones).
    FileNotFoundError
        If the package was installed without its data (the message names the path).
    """
    if name not in EXAMPLES:
        raise KeyError(f"no shipped specimen file {name!r}; available: {', '.join(EXAMPLES)}")
    folder = resources.files("tailmorph").joinpath(*PACKAGE_FOLDER)
    entry = folder.joinpath(EXAMPLES[name].filename)
    path = Path(str(entry))
    if not isinstance(entry, Path) or not path.is_file():
        raise FileNotFoundError(
            f"shipped specimen file {path} is missing: tailmorph was installed without its package data "
            "(reinstall it; in a source checkout run 'python tools/sync_package_data.py')"
        )
    return path


def example_paths(names=DEFAULT_REPORT_EXAMPLES) -> list[Path]:
    """:func:`example_path` of each name (default: the synthetic and the real example)."""
    return [example_path(n) for n in names]
