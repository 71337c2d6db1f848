"""Campaign specification: which solves a campaign is made of.

A campaign is the cross product *configurations × targets*; one **task** is one
(configuration, target) pair solved from every start of the spec (the task's
result is the lowest-cost converged start plus the per-start table).

A spec is read from TOML (:func:`load_spec` takes a path or a preset name) or
built in Python (:class:`CampaignSpec`, :class:`Configuration`). TOML layout,
every section optional except ``configurations`` and ``targets``::

    name = "quick"
    description = "..."
    seed = 0                          # seed of the random starts
    starts = ["zero", "line"]         # or "all" (default: all six)

    [configurations]
    uniform = [1, 2, 3]               # n equal links, fixed         -> "uniform-n"
    variable = [2, 3]                 # lengths optimised (start equal) -> "variable-n"

    [[configurations.designs]]        # explicit designs (fixed lengths unless variable_lengths)
    name = "specimen-XYZ-4"           # required, unique, the config id in the results
    lengths = [0.5, 0.4, 0.35, 0.25]  # m, base to tip; or proportions = [...] (scaled to the tail length)
                                      # or urdf = "tail.urdf" (a tailmorph URDF: lengths and body plan read from it)
    body = { tail_mass = 1.2 }        # optional, on top of the campaign [body]
    lengths_mode = "explicit"         # optional label; default "uniform"/"variable"/"explicit"

    [configurations.overrides."uniform-6"]   # per-configuration starts and solver options
    starts = ["zero"]
    solver = { dynamics = "explicit" }

    [targets]                         # exactly one of:
    ids = [0, 1, 2]                   #   default-set ids
    count = 3                         #   the first `count` default targets
    files = ["a.csv", "b.csv"]        #   CSVs (t, roll, pitch, yaw); ids 0, 1, … in order; units = "deg"
    json = "targets.json"             #   {"targets": [target dicts]} as in tailmorph/data/targets_default.json

    [grid]    dt = 0.01, duration = 0.5
    [limits]  any tailmorph.model.config.Limits field
    [body]    any BodyPlan field (torso_mass, torso_box, tail_mass, tail_box, tail_attachment)
    [solver]  flat solver settings (tailmorph.trajopt.options: transcription, IPOPT, acceptance);
              raw IPOPT options under [solver.extra]
    [objective] torque_regularisation = 0.0   # the problem's regulariser (formerly a [solver] key, still read there)
    [collision] any CollisionGeometry field
    [refine]  targets = [0], factor = 2   # re-solve these targets' answers on a grid 2x finer (mesh-refinement evidence)

Relative file paths are resolved against the spec file's folder.

A spec can start from another: ``extends = "vertebrae"`` (a preset name, or a ``.toml`` file relative to
this one) takes that spec's keys and tables; ``[configurations]`` and ``[targets]``, where given, replace the
base's whole, every other table merges key by key (``[solver] max_wall_time = 10800.0`` changes that setting
alone), and ``name`` and ``description`` are never inherited. The hash is of the resolved spec, so a spec
that extends another and changes nothing has the other's hash.

The **spec hash** (:attr:`CampaignSpec.hash`) is the SHA-256 of the canonical
JSON of everything that determines the solves — the resolved configurations
(lengths and body plan), the full target definitions, starts, seed, grid,
limits, solver and collision options, a nonzero regulariser — and not of
``name``, ``description`` or worker settings (BLAS threads). A store records the
hash and refuses a spec with another one; a store written by an older tailmorph
is compared after reading its stored spec back (``CampaignSpec.from_dict``), so
a flat pre-split ``solver`` table resumes with the same spec.

The spec itself is :mod:`.spec_model`, reading TOML :mod:`.spec_toml`; this
module re-exports both (the public import path).
"""

from __future__ import annotations

from ..trajopt.option_tables import solver_from_table  # noqa: F401 (re-exported)
from .spec_model import SPEC_VERSION, CampaignSpec, Configuration, SpecError, Task, diff_specs
from .spec_toml import list_presets, load_spec, preset_path, spec_from_toml_dict

__all__ = [
    "SPEC_VERSION",
    "CampaignSpec",
    "Configuration",
    "SpecError",
    "Task",
    "diff_specs",
    "list_presets",
    "load_spec",
    "preset_path",
    "solver_from_table",
    "spec_from_toml_dict",
]
