"""Where every value sits in the decision vector of a Hermite–Simpson NLP.

Per collocation point j = 0 … 2N (knots even, midpoints odd) the variables are

    z_j = [q_j, v_j, a_j, u_j]      (q, v, a ∈ R^nq, u ∈ R^nu)

where ``a`` is present only when the accelerations are decision variables
(implicit and momentum dynamics, not explicit) and is stored divided by ``acceleration_scale``. Two forms:

* ``separated``:  w = [z_0, z_1, …, z_2N, (lengths)]
* ``compressed``: the midpoint q, v are not variables (they are the Hermite
  interpolant of the neighbouring knots, :func:`hermite_midpoint`), so
  w = [z_0, m_1, z_2, m_3, …, z_2N, (lengths)] with m = z without [q, v].

Time-major, so the KKT matrix is banded; variable lengths form a dense border
at the end. The same :class:`Layout` packs NumPy arrays, unpacks them, and
slices CasADi symbols, so the NLP and its solution reader cannot disagree.
Arrays handed to :meth:`Layout.pack` and returned by :meth:`Layout.unpack` are
point-major, (2N+1, ·); symbolic blocks are column-per-point, (·, 2N+1).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .hermite_simpson import hermite_midpoint

#: Hermite–Simpson forms.
FORMS = ("separated", "compressed")


@dataclass(frozen=True)
class Layout:
    """Sizes and (un)packing of ``w``.

    ``nq``: coordinates per point; ``nu``: torques per point; ``n_intervals``: N;
    ``dt``: interval width, s; ``form``: one of :data:`FORMS`;
    ``has_accelerations``: ``a`` is a block of z; ``acceleration_scale``: w holds
    a / scale; ``n_lengths``: trailing length variables (0 for a fixed design).
    """

    nq: int
    nu: int
    n_intervals: int
    dt: float
    form: str = "separated"
    has_accelerations: bool = True
    acceleration_scale: float = 1.0
    n_lengths: int = 0

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise ValueError(f"transcription must be one of {FORMS}, got {self.form!r}")

    # ------------------------------------------------------------ sizes
    @property
    def compressed(self) -> bool:
        return self.form == "compressed"

    @property
    def n_points(self) -> int:
        return 2 * self.n_intervals + 1

    @property
    def nz(self) -> int:
        """Variables per point: [q, v, a, u] or [q, v, u]."""
        return (3 if self.has_accelerations else 2) * self.nq + self.nu

    @property
    def n_mid(self) -> int:
        """Compressed form: variables per midpoint (z without q, v)."""
        return self.nz - 2 * self.nq

    @property
    def n_grid(self) -> int:
        """Length of w without the lengths."""
        if self.compressed:
            return self.n_intervals * (self.nz + self.n_mid) + self.nz
        return self.nz * self.n_points

    @property
    def size(self) -> int:
        return self.n_grid + self.n_lengths

    # ------------------------------------------------------------ bounds
    def tile(self, z_values: np.ndarray, length_values: np.ndarray | None = None) -> np.ndarray:
        """(nz,) per-point values (a bound, say) → (size,) over w, in the form's layout."""
        z_values = np.asarray(z_values, float)
        if self.compressed:
            out = np.concatenate([np.tile(np.concatenate([z_values, z_values[2 * self.nq :]]), self.n_intervals), z_values])
        else:
            out = np.tile(z_values, self.n_points)
        if self.n_lengths:
            out = np.concatenate([out, np.asarray(length_values, float)])
        return out

    def initial_state(self) -> slice:
        """Where [q_0, v_0] sit in w (the same in both forms)."""
        return slice(0, 2 * self.nq)

    # ------------------------------------------------------------ numeric
    def _scaled(self, Z: np.ndarray, factor: float) -> np.ndarray:
        if not self.has_accelerations or self.acceleration_scale == 1.0:
            return Z
        Z = np.array(Z, float)
        Z[:, 2 * self.nq : 3 * self.nq] *= factor
        return Z

    def pack(self, q, v, a, u, lengths=None) -> np.ndarray:
        """Point-major arrays (2N+1, nq | nu) and (n,) lengths → w (``a`` ignored without acceleration variables)."""
        blocks = [q, v, np.asarray(a, float), u] if self.has_accelerations else [q, v, u]
        Z = self._scaled(np.hstack(blocks), 1.0 / self.acceleration_scale)
        if self.compressed:
            knots, mids = Z[0:-1:2], Z[1::2, 2 * self.nq :]
            w = np.concatenate([np.hstack([knots, mids]).ravel(), Z[-1]])
        else:
            w = Z.ravel()
        if self.n_lengths:
            w = np.concatenate([w, np.asarray(lengths, float)])
        return w

    def unpack(self, w, knot_accelerations=None) -> dict:
        """w → dict of point-major ``q, v, u`` and ``a`` (None without acceleration variables), ``lengths``.

        The compressed form recovers the midpoint q, v by Hermite interpolation, which
        needs the knot accelerations: from w, or (without acceleration variables)
        from ``knot_accelerations(K)``, K the (N+1, nz) knot rows.
        """
        w = np.asarray(w, float).ravel()
        if w.size != self.size:
            raise ValueError(f"w has {w.size} entries; this layout has {self.size}")
        nq, nz, n_grid = self.nq, self.nz, self.n_grid
        if self.compressed:
            B = w[: n_grid - nz].reshape(self.n_intervals, nz + self.n_mid)
            K = self._scaled(np.vstack([B[:, :nz], w[n_grid - nz : n_grid][None, :]]), self.acceleration_scale)
            Z = np.empty((self.n_points, nz))
            Z[0::2] = K
            Z[1::2, 2 * nq :] = B[:, nz:]
            if self.has_accelerations:
                Z[1::2, 2 * nq : 3 * nq] *= self.acceleration_scale
            a_knots = K[:, 2 * nq : 3 * nq] if self.has_accelerations else np.asarray(knot_accelerations(K))
            Z[1::2, : 2 * nq] = self.midpoint_states(K[:, : 2 * nq].T, np.hstack([K[:, nq : 2 * nq], a_knots]).T).T
        else:
            Z = self._scaled(w[:n_grid].reshape(self.n_points, nz), self.acceleration_scale)
        out = {"q": Z[:, :nq], "v": Z[:, nq : 2 * nq], "u": Z[:, nz - self.nu :],
               "a": Z[:, 2 * nq : 3 * nq] if self.has_accelerations else None}
        out["lengths"] = w[n_grid:] if self.n_lengths else None
        return out

    # ------------------------------------------------------------ symbolic / shared
    def midpoint_states(self, X_knots, F_knots):
        """(2nq, N+1) knot states [q; v] and derivatives [v; a] → (2nq, N) midpoint states (CasADi or NumPy)."""
        return hermite_midpoint(X_knots[:, :-1], X_knots[:, 1:], F_knots[:, :-1], F_knots[:, 1:], self.dt)

    def _physical(self, Zs, a_row: int):
        """Rows a_row … a_row + nq of ``Zs`` hold a / scale: → a."""
        if not self.has_accelerations or self.acceleration_scale == 1.0:
            return Zs
        nq = self.nq
        return ca.vertcat(Zs[:a_row, :], self.acceleration_scale * Zs[a_row : a_row + nq, :], Zs[a_row + nq :, :])

    def symbolic_blocks(self, w):
        """Slice a symbolic w (physical accelerations).

        Separated: ``(Z, None)`` with Z (nz, 2N+1). Compressed: ``(K, M)`` with knot
        columns K (nz, N+1) and midpoint columns M (n_mid, N).
        """
        nz, n_grid = self.nz, self.n_grid
        if not self.compressed:
            return self._physical(ca.reshape(w[:n_grid], nz, self.n_points), 2 * self.nq), None
        B = ca.reshape(w[: n_grid - nz], nz + self.n_mid, self.n_intervals)
        K = self._physical(ca.horzcat(B[:nz, :], w[n_grid - nz : n_grid]), 2 * self.nq)
        M = self._physical(B[nz:, :], 0)
        return K, M

    def symbolic_lengths(self, w):
        return w[self.n_grid :] if self.n_lengths else None

    @staticmethod
    def interleave(knots, mids):
        """(r, N+1) knot and (r, N) midpoint columns → (r, 2N+1) in time order (CasADi)."""
        r = knots.size1()
        return ca.horzcat(ca.reshape(ca.vertcat(knots[:, :-1], mids), r, 2 * mids.size2()), knots[:, -1])
