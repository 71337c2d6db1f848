"""Problem-settings flags shared by ``tailmorph solve`` and ``tailmorph predict``.

:func:`settings_flags` gives a typer command one flag per problem setting
(:data:`~tailmorph.trajopt.settings.SETTING_NAMES`: limits, grid, collision,
starts, seed, the objective's regulariser and every flat solver setting but
``extra``), each with its type, default and help read from the dataclass
field and its docstring, grouped in help panels (everyday settings first,
solver internals in an advanced panel), plus ``--settings-file`` (a TOML
with the settings tables of a campaign spec: ``[limits]``, ``[grid]``,
``[solver]`` (raw IPOPT options under ``[solver.extra]``), ``[collision]``,
``[objective]``, and top-level ``starts``/``seed``) and ``--blas-threads`` (a
worker setting). Flags override the file; the file overrides the defaults.
A new field of any settings section is a flag of both commands without touching
either.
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

from ..trajopt.blas import check_blas_threads, set_worker_blas_threads
from ..trajopt.options import GROUPS, SettingError
from ..trajopt import settings as settings_module  # read at decoration time: a new settings field is a new flag
from ..trajopt.settings import RENAMED, ProblemSettings, settings_from_tables

#: Settings without a flag (raw IPOPT options come from ``--settings-file``'s ``[solver.extra]``).
NO_FLAG = ("extra",)
#: Help panel of each settings section (solver groups: their own panels, after the everyday ones).
PANELS = {"grid": "Problem", None: "Problem", "limits": "Limits", "chain": "Long tails (joint-space basis)", "collision": "Collision",
          "transcription": "Solver (advanced)", "ipopt": "Solver (advanced)", "acceptance": "Solver (advanced)"}
#: Python types of the flags, by the field annotation.
_TYPES = {"float": Optional[float], "int": Optional[int], "str": Optional[str], "bool": Optional[bool],
          "bool | None": Optional[bool], "float | str": Optional[str], "float | None": Optional[float],
          "tuple[str, ...]": Optional[str], "int | None": Optional[int]}


def flag_name(name: str) -> str:
    """The command-line flag of setting ``name``: ``--`` + the name with dashes."""
    return "--" + name.replace("_", "-")


def field_help(cls) -> dict[str, str]:
    """First sentence of each attribute's description in ``cls``'s numpydoc ``Attributes`` section."""
    doc = inspect.getdoc(cls) or ""
    if "Attributes\n----------\n" not in doc:
        return {}
    lines = doc.split("Attributes\n----------\n", 1)[1].splitlines()
    out: dict[str, list[str]] = {}
    name = None
    for line in lines:
        m = re.match(r"^(\w+) : ", line)
        if m:
            name = m.group(1)
            out[name] = []
        elif name and line.strip():
            out[name].append(line.strip())
    first = {k: re.split(r"(?<=\.)\s+(?=[A-Z`(])", " ".join(v))[0] for k, v in out.items()}
    return {k: re.sub(r":\w+:`~?(?:[\w.]+\.)?(\w+)`", r"\1", text).replace("``", "") for k, text in first.items()}


def _escape(text: str) -> str:
    """Help text with its square brackets kept (typer's rich markup reads ``[...]`` as a style)."""
    return text.replace("[", "\\[")


def _where(name: str) -> tuple[type, str, str | None]:
    """(dataclass holding setting ``name``, its field name, its help panel key)."""
    section, key = settings_module.SETTING_NAMES[name]
    if section == "solver":
        from ..trajopt.options import FLAT_NAMES

        group, fname = FLAT_NAMES[key]
        return GROUPS[group], fname, group
    if section is None:
        return ProblemSettings, key, None
    return settings_module.SECTIONS[section], key, section


def _flag_specs() -> list[tuple[str, object, object]]:
    """(setting name, annotation, typer.Option) of every settings flag."""
    specs = []
    for name in settings_module.SETTING_NAMES:
        if name in NO_FLAG:
            continue
        cls, fname, panel = _where(name)
        f = next(f for f in fields(cls) if f.name == fname)
        default = f.default
        shown = "auto (unset)" if default is None else (",".join(default) if isinstance(default, tuple) else default)
        text = f"{field_help(cls).get(fname, '')} [default: {shown}]"
        typ = _TYPES[str(f.type)]
        # == (not is): typing caches may be cleared by other code, and then Optional[bool] is a new, equal object
        decl = [f"{flag_name(name)}/--no-{flag_name(name)[2:]}"] if typ == Optional[bool] else [flag_name(name)]
        specs.append((name, typ, typer.Option(None, *decl, help=_escape(text), show_default=False,
                                              rich_help_panel=PANELS[panel])))
    order = list(dict.fromkeys(PANELS.values()))  # everyday panels first, the solver's last
    return sorted(specs, key=lambda spec: order.index(spec[2].rich_help_panel))


@dataclass(frozen=True)
class SettingsFlags:
    """What the settings flags of one command invocation gave.

    Attributes
    ----------
    given : dict
        Settings given on the command line, by name (unset flags are absent).
    settings_file : Path or None
        ``--settings-file``.
    blas_threads : int or None
        ``--blas-threads`` (a worker setting; None: ``$TAILMORPH_BLAS_THREADS`` or 1).
    """

    given: dict = field(default_factory=dict)
    settings_file: Path | None = None
    blas_threads: int | None = None

    def _hint(self, exc: Exception) -> str:
        """The flag to blame for ``exc``: the first setting it names (:class:`SettingError`) that was given
        as a flag, else the settings file, else the first flag given."""
        named = [n for n in getattr(exc, "settings", ()) if n in self.given]
        if named:
            return flag_name(named[0])
        if self.settings_file is not None or not self.given:
            return "--settings-file"
        return flag_name(next(iter(self.given)))

    def _file_tables(self) -> dict:
        """The tables of ``--settings-file`` (``{}`` without one); ``typer.BadParameter`` naming the file and what is
        wrong: missing, a folder, empty, binary, not UTF-8 (:func:`~tailmorph.textfile.read_user_text`), not TOML
        (line and column), no settings in it, or an unknown table."""
        if self.settings_file is None:
            return {}
        from ..textfile import TextFileError, read_user_text

        tables = "the tables " + ", ".join(f"[{t}]" for t in settings_module.TABLES) + " and the keys starts, seed"
        try:
            doc = tomllib.loads(read_user_text(self.settings_file, "a settings file", f"a TOML text file with {tables}"))
        except TextFileError as exc:
            raise typer.BadParameter(str(exc), param_hint="--settings-file")
        except tomllib.TOMLDecodeError as exc:
            raise typer.BadParameter(f"{self.settings_file}: not valid TOML ({exc})", param_hint="--settings-file")
        if not doc:
            raise typer.BadParameter(f"{self.settings_file}: no settings in it (only comments); give {tables}, "
                                     "or drop --settings-file", param_hint="--settings-file")
        unknown = sorted(set(doc) - set(settings_module.TOML_KEYS))
        if unknown:
            raise typer.BadParameter(f"{self.settings_file}: unknown table(s) or key(s) {unknown}; a settings file holds "
                                     f"{tables}", param_hint="--settings-file")
        return doc

    def resolve(self, base: ProblemSettings | None = None) -> ProblemSettings:
        """Settings from ``base`` (default: the defaults) ← ``--settings-file`` ← flags; ``typer.BadParameter``
        naming the flag (or the file) to blame."""
        doc = self._file_tables()
        try:
            settings = settings_from_tables(doc, overrides={k: _value(k, v) for k, v in self.given.items()}, base=base)
        except (ValueError, TypeError) as exc:
            where = f" (from {self.settings_file} and the flags)" if self.settings_file is not None else ""
            raise typer.BadParameter(f"settings{where}: {exc}", param_hint=self._hint(exc))
        try:
            check_blas_threads(self.blas_threads)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--blas-threads")
        return settings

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


def settings_flags(func):
    """Give typer command ``func`` every settings flag, ``--settings-file`` and ``--blas-threads``.

    ``func`` declares a parameter ``settings_flags`` (hidden from the command line) and
    receives a :class:`SettingsFlags` in it.
    """
    specs = _flag_specs()
    extra_params = [
        ("settings_file", Optional[Path], typer.Option(None, "--settings-file", rich_help_panel="Solver (advanced)",
         help=_escape("TOML with the settings tables of a campaign spec ([limits], [grid], [solver] with raw IPOPT "
                      "options under [solver.extra], [collision], [objective]; top-level starts, seed); the flags "
                      "override it."))),
        ("blas_threads", Optional[int], typer.Option(None, "--blas-threads", rich_help_panel="Solver (advanced)",
         help=_escape("OpenBLAS threads of the solves (a worker setting, not a solver option) "
                      "[default: $TAILMORPH_BLAS_THREADS or 1]."), show_default=False)),
    ]
    sig = inspect.signature(func, eval_str=True)
    own = [p for p in sig.parameters.values() if p.name != "settings_flags"]
    clash = sorted({p.name for p in own} & set(settings_module.SETTING_NAMES))
    if clash:  # pragma: no cover - a programming error caught by the CLI tests
        raise TypeError(f"{func.__name__} declares settings {clash} itself: they come from settings_flags")
    added = [inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=opt, annotation=typ)
             for name, typ, opt in specs + extra_params]
    names = [s[0] for s in specs]

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        given = {n: kwargs.pop(n) for n in names}
        flags = SettingsFlags({k: v for k, v in given.items() if v is not None}, kwargs.pop("settings_file"),
                              kwargs.pop("blas_threads"))
        return func(*args, settings_flags=flags, **kwargs)

    params = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD else p
              for p in own] + added
    wrapper.__signature__ = sig.replace(parameters=params)
    wrapper.__annotations__ = {p.name: p.annotation for p in params}
    return wrapper


__all__ = ["NO_FLAG", "PANELS", "RENAMED", "SettingError", "SettingsFlags", "field_help", "flag_name", "settings_flags"]
