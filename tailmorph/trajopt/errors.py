"""The error of a bad setting, naming the settings it involves, and the checks that raise it."""

from __future__ import annotations


class SettingError(ValueError):
    """A bad solver setting; ``settings`` names the flat settings involved, the one to blame first.

    A ``ValueError``, so callers that catch that keep working; the CLI uses ``settings`` to say
    which flag (or solver file) is at fault instead of reading the message.
    """

    def __init__(self, message: str, *settings: str) -> None:
        super().__init__(message)
        self.settings = settings


def _number(name: str, v, minimum: float = 0.0, strict: bool = True) -> None:
    if isinstance(v, bool) or not isinstance(v, (float, int)) or not (v > minimum if strict else v >= minimum):
        raise SettingError(f"solver.{name} must be a number {'>' if strict else '>='} {minimum:g}, got {v!r}", name)


def _integer(name: str, v) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise SettingError(f"solver.{name} must be an integer >= 1, got {v!r}", name)


def _choice(name: str, v, choices: tuple) -> None:
    if v not in choices:
        raise SettingError(f"solver.{name} must be one of {', '.join(map(repr, choices))}, got {v!r}", name)
