"""A vector made of named blocks laid end to end: the vocabulary of every layout in the NLP.

:class:`Blocks` names the pieces of one vector — a collocation point's
``[q, v, a, u]``, the state ``[q, v]``, the parameter vector ``p`` — and is the
only place their offsets are computed. The same slice indexes

* the vector itself, shape (size,): ``z[b.q]``;
* the rows of a column-per-point block, shape (size, m) (CasADi or NumPy): ``Z[b.q, :]``;
* the columns of point-major rows, shape (m, size) (NumPy): ``Z[:, b.q]``.

:meth:`Blocks.place` builds point-major NumPy rows from named values (decision
vectors, bounds); :meth:`Blocks.column` builds a column-per-point CasADi block
from named row blocks.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Blocks:
    """Named blocks of one vector, in order: ``sizes`` = ((name, size), …)."""

    sizes: tuple[tuple[str, int], ...]

    @classmethod
    def of(cls, **sizes: int) -> "Blocks":
        """``Blocks.of(q=9, v=9, u=6)``: blocks in keyword order."""
        return cls(tuple(sizes.items()))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.sizes)

    @property
    def size(self) -> int:
        return sum(k for _, k in self.sizes)

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def slice(self, first: str, last: str | None = None) -> slice:
        """Where block ``first`` (through block ``last``, a run of consecutive blocks) sits."""
        names = self.names
        for name in (first, last or first):
            if name not in names:
                raise KeyError(f"no block {name!r} in this layout; its blocks are {names}")
        i, j = names.index(first), names.index(last or first)
        if j < i:
            raise ValueError(f"block {last!r} comes before {first!r} in {names}")
        start = sum(k for _, k in self.sizes[:i])
        return slice(start, start + sum(k for _, k in self.sizes[i : j + 1]))

    def sub(self, *names: str) -> "Blocks":
        """These blocks (in the order given) as a vector of their own."""
        sizes = dict(self.sizes)
        missing = [n for n in names if n not in sizes]
        if missing:
            raise KeyError(f"no block(s) {missing} in this layout; its blocks are {self.names}")
        return Blocks(tuple((n, sizes[n]) for n in names))

    def _check(self, values: Mapping) -> None:
        if set(values) != set(self.names):
            raise ValueError(f"blocks {sorted(values)} given; this layout holds exactly {list(self.names)}")

    def place(self, values: Mapping[str, object], rows: int) -> np.ndarray:
        """Named values → point-major (rows, size) array.

        Each value is broadcast to (rows, block size): a (rows, k) array, one (k,)
        row for every point, or a scalar. Every block must be given, and no other.
        """
        self._check(values)
        out = np.empty((rows, self.size))
        for name, _ in self.sizes:
            s = self.slice(name)
            try:
                out[:, s] = np.broadcast_to(np.asarray(values[name], float), (rows, s.stop - s.start))
            except ValueError as exc:
                shape = np.shape(values[name])
                raise ValueError(f"block {name!r}: shape {shape} does not fit ({rows}, {s.stop - s.start})") from exc
        return out

    def column(self, values: Mapping[str, object]):
        """Named CasADi row blocks (k, m) → the (size, m) column-per-point block, in this layout's order."""
        self._check(values)
        return ca.vertcat(*[values[name] for name in self.names])

    def split(self, Z) -> dict:
        """A column-per-point block (size, m) → its row blocks by name (CasADi or NumPy); a (size,) vector → its pieces."""
        if isinstance(Z, np.ndarray) and Z.ndim == 1:
            return {name: Z[self.slice(name)] for name in self.names}
        return {name: Z[self.slice(name), :] for name in self.names}
