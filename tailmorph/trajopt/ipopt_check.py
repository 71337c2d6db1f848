"""Does CasADi's IPOPT take these raw options? A probe that builds a one-variable solver (cached).

Called where settings come in from a user (a TOML ``[solver]`` table, the CLI's flags and
settings file: :func:`~tailmorph.trajopt.option_tables.solver_from_table`), never in the
dataclasses: a stored table must stay readable whatever the CasADi of the day takes.
"""

from __future__ import annotations

from functools import lru_cache

from .errors import SettingError


@lru_cache(maxsize=None)
def _rejected_ipopt_options(extra: tuple[tuple[str, object], ...]) -> tuple[str, ...]:
    """What CasADi's IPOPT rejects in ``extra`` when it builds a solver: an unknown name or a value of the
    wrong type, one message per option ("name: reason"); empty when it takes them all."""
    import casadi as ca

    x = ca.SX.sym("x")
    rejected = []
    for name, value in extra:
        try:
            ca.nlpsol("option_check", "ipopt", {"x": x, "f": x * x}, {"ipopt." + name: value, "print_time": False})
        except RuntimeError as exc:
            reason = "no such IPOPT option" if "No such IPOPT option" in str(exc) else str(exc).strip().splitlines()[-1]
            rejected.append(f"{name}: {reason}")
    return tuple(rejected)


def check_ipopt_extra(extra: tuple[tuple[str, object], ...]) -> None:
    """Raise :class:`SettingError` (naming ``extra``) if CasADi's IPOPT rejects a raw option of ``extra``.

    Called where settings come in from a user (a TOML ``[solver]`` table, the CLI's flags and solver
    file), not in the dataclass: a stored table must stay readable whatever the CasADi of the day takes.
    """
    try:
        hash(extra)
    except TypeError:
        raise SettingError(f"solver.extra values must be numbers or strings, got {dict(extra)!r}", "extra")
    rejected = _rejected_ipopt_options(extra)
    if rejected:
        raise SettingError(f"solver.extra: IPOPT rejects {'; '.join(rejected)} (see IPOPT's options reference)", "extra")
