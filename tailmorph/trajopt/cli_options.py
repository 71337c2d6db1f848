"""Solver flags shared by ``tailmorph solve`` and ``tailmorph predict`` (and ``--blas-threads`` of ``campaign run``).

:func:`solver_flags` adds to a typer command one flag per flat solver setting
(:data:`~tailmorph.trajopt.options.FLAT_NAMES`, ``extra`` aside) with its type,
default and help read from the dataclass field and its docstring, plus
``--solver-file`` (a TOML ``[solver]`` table of flat names, as in campaign
specs, and optionally ``[objective] torque_regularisation``) and
``--blas-threads`` (a worker setting). Flags override the file; the file
overrides the defaults. A new solver option is a flag of both commands without
touching either. Campaign specs read the same flat names from TOML
(both through :func:`~tailmorph.trajopt.options.solver_from_table`).
"""

from __future__ import annotations

import functools
import inspect
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Optional

import typer

from .options import GROUPS, SolverOptions, set_worker_blas_threads, solver_from_table

#: Flags whose name is not ``--`` + the flat name (``max_cpu_time`` is a wall-time limit).
FLAG_NAMES = {"max_cpu_time": "--max-seconds"}
#: Flat settings without a flag (raw IPOPT options come from ``--solver-file``'s ``[solver.extra]``).
NO_FLAG = ("extra",)
#: Python types of the flags, by the field annotation (``obj_scaling`` is ``"auto"`` or a number).
_TYPES = {"float": Optional[float], "int": Optional[int], "str": Optional[str], "bool": Optional[bool],
          "bool | None": Optional[bool], "float | str": Optional[str]}


def flag_name(name: str) -> str:
    """The command-line flag of flat setting ``name``."""
    return FLAG_NAMES.get(name, "--" + name.replace("_", "-"))


def field_help(cls) -> dict[str, str]:
    """First sentence of each attribute's description in ``cls``'s numpydoc ``Attributes`` section."""
    lines = inspect.getdoc(cls).split("Attributes\n----------\n", 1)[1].splitlines()
    out: dict[str, list[str]] = {}
    name = None
    for line in lines:
        m = re.match(r"^(\w+) : ", line)
        if m:
            name = m.group(1)
            out[name] = []
        elif name and line.strip():
            out[name].append(line.strip())
    return {k: re.split(r"(?<=\.)\s+(?=[A-Z`(])", " ".join(v))[0].replace("``", "") for k, v in out.items()}


def _escape(text: str) -> str:
    """Help text with its square brackets kept (typer's rich markup reads ``[...]`` as a style)."""
    return text.replace("[", "\\[")


def _flag_specs() -> list[tuple[str, object, object]]:
    """(flat name, annotation, typer.Option) of every solver flag, in the groups' field order."""
    specs = []
    for group, cls in GROUPS.items():
        helps = field_help(cls)
        for f in fields(cls):
            flat = "transcription" if f.name == "form" else f.name
            if flat in NO_FLAG:
                continue
            default = f.default
            text = f"{group}: {helps.get(f.name, '')} [default: {'auto (unset)' if default is None else default}]"
            typ = _TYPES[str(f.type)]
            decl = [f"{flag_name(flat)}/--no-{flag_name(flat)[2:]}"] if typ is Optional[bool] else [flag_name(flat)]
            specs.append((flat, typ, typer.Option(None, *decl, help=_escape(text), show_default=False)))
    return specs


@dataclass(frozen=True)
class SolverFlags:
    """What the solver flags of one command invocation gave.

    Attributes
    ----------
    given : dict
        Flat settings given on the command line (unset flags are absent).
    solver_file : Path or None
        ``--solver-file``.
    blas_threads : int or None
        ``--blas-threads`` (a worker setting; None: ``$TAILMORPH_BLAS_THREADS`` or 1).
    """

    given: dict = field(default_factory=dict)
    solver_file: Path | None = None
    blas_threads: int | None = None

    def _hint(self, exc: ValueError) -> str:
        """The flag to blame for ``exc``: the first setting it names (:class:`SettingError`) that was given
        as a flag, else the solver file, else the first flag given."""
        named = [n for n in getattr(exc, "settings", ()) if n in self.given]
        if named:
            return flag_name(named[0])
        if self.solver_file is not None or not self.given:
            return "--solver-file"
        return flag_name(next(iter(self.given)))

    def resolve(self) -> tuple[SolverOptions, float]:
        """(options, torque regulariser) from defaults ← ``--solver-file`` ← flags; ``typer.BadParameter`` naming the flag."""
        table, objective = {}, {}
        if self.solver_file is not None:
            try:
                doc = tomllib.loads(self.solver_file.read_text())
            except (OSError, tomllib.TOMLDecodeError) as exc:
                raise typer.BadParameter(f"{self.solver_file}: {exc}", param_hint="--solver-file")
            if not isinstance(doc.get("solver"), dict):
                raise typer.BadParameter(f"{self.solver_file}: needs a [solver] table", param_hint="--solver-file")
            table, objective = dict(doc["solver"]), dict(doc.get("objective") or {})
        try:
            solver, reg = solver_from_table(table, overrides={k: _value(k, v) for k, v in self.given.items()})
            reg = float(objective.get("torque_regularisation", reg or 0.0))
        except (ValueError, TypeError) as exc:
            hint = self._hint(exc)
            where = f" (from {self.solver_file} and the flags)" if self.solver_file is not None else ""
            raise typer.BadParameter(f"solver options{where}: {exc}", param_hint=hint)
        if self.blas_threads is not None and self.blas_threads < 1:
            raise typer.BadParameter(f"must be >= 1, got {self.blas_threads}", param_hint="--blas-threads")
        return solver, reg

    def apply_blas_threads(self) -> None:
        """Make ``--blas-threads`` this process's worker setting (solves run in this process)."""
        set_worker_blas_threads(self.blas_threads)


def _value(name: str, value):
    if name == "obj_scaling" and value != "auto":
        try:
            return float(value)
        except ValueError:
            raise typer.BadParameter(f"give 'auto' or a number > 0, got {value!r}", param_hint=flag_name(name))
    return value


def solver_flags(func):
    """Give typer command ``func`` every solver flag, ``--solver-file`` and ``--blas-threads``.

    ``func`` declares a parameter ``solver_flags`` (hidden from the command line) and
    receives a :class:`SolverFlags` in it.
    """
    specs = _flag_specs()
    extra_params = [
        ("solver_file", Optional[Path], typer.Option(None, "--solver-file", help=_escape(
            "TOML with a [solver] table of flat solver settings as in campaign specs (raw IPOPT options under "
            "[solver.extra]) and optionally [objective] torque_regularisation; the solver flags override it."))),
        ("blas_threads", Optional[int], typer.Option(None, "--blas-threads", help=_escape(
            "OpenBLAS threads of the solves (a worker setting, not a solver option) "
            "[default: $TAILMORPH_BLAS_THREADS or 1]."), show_default=False)),
    ]
    sig = inspect.signature(func, eval_str=True)
    own = [p for p in sig.parameters.values() if p.name != "solver_flags"]
    added = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=opt, annotation=typ)
             for name, typ, opt in specs + extra_params]
    names = [s[0] for s in specs]

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        given = {n: kwargs.pop(n) for n in names}
        flags = SolverFlags({k: v for k, v in given.items() if v is not None}, kwargs.pop("solver_file"),
                            kwargs.pop("blas_threads"))
        return func(*args, solver_flags=flags, **kwargs)

    params = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD else p
              for p in own] + added
    wrapper.__signature__ = sig.replace(parameters=params)
    wrapper.__annotations__ = {p.name: p.annotation for p in params}
    return wrapper
