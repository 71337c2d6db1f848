"""Where every value sits in a Hermite–Simpson NLP's vectors: the decision vector w and the parameters p.

Shapes are for N intervals and 2N+1 collocation points j = 0 … 2N (knots even,
midpoints odd). Two vocabularies, kept apart:

* **coordinates** — what w stores per point (``n_coords`` each of q, v, a);
* **joint space** — the q, v, a (nq = 3 + 2n each: torso, then tail) and the
  actuator forces u (nu) that the dynamics, the constraint families and the
  objective see. :meth:`Layout.joint` maps the one to the other. Without a
  basis the coordinates are the joint-space q itself; with a joint-space basis
  for the tail (``basis`` = Φ, 2n × 2m: q = [torso; Φ c], see
  :mod:`tailmorph.model.basis`) w stores the torso's three angles and the
  basis coordinates c, and :meth:`Layout.joint` maps them to joint space
  linearly (T = blockdiag(I₃, Φ)). With ``synergy`` actuation u holds one force
  per basis column (nu = 2m) and :meth:`Layout.dynamics_rows` projects the
  joint-space inverse dynamics onto the basis (Tᵀ); otherwise u holds one
  torque per tail joint (nu = 2n).

Per point, named blocks (:class:`~tailmorph.transcription.blocks.Blocks`):

* ``stored`` — z_j = [q_j, v_j, a_j, u_j] (nz,), in coordinates; ``a`` only
  when the accelerations are decision variables (implicit and momentum
  dynamics, not explicit). w holds a / ``acceleration_scale``; everything the
  layout hands out (:meth:`~Layout.unpack`, :meth:`~Layout.symbolic_blocks`) is physical;
* ``full`` — [q, v, a, u] (3·n_coords + nu,), always with accelerations: the
  point the interval function (defects, torque rates) sees
  (:meth:`~Layout.full_points` fills in the explicit form's a);
* ``state`` — [q, v] (2·n_coords,), the Hermite state, z's leading block;
* ``midpoint`` — what a compressed midpoint stores: z without the state.

Two forms:

* ``separated``:  w = [z_0, z_1, …, z_2N, (lengths)]
* ``compressed``: the midpoint q, v are not variables (they are the Hermite
  interpolant of the neighbouring knots, :func:`hermite_midpoint`), so
  w = [z_0, m_1, z_2, m_3, …, z_2N, (lengths)] with m the ``midpoint`` blocks.

Time-major, so the KKT matrix is banded; variable lengths form a dense border
at the end. The same :class:`Layout` packs NumPy arrays (the start and the
bounds alike), unpacks them, and slices CasADi symbols, so the NLP and its
solution reader cannot disagree. Arrays handed to :meth:`Layout.pack` and
returned by :meth:`Layout.unpack` are point-major, (2N+1, ·); symbolic blocks
are column-per-point, (·, 2N+1). :class:`~tailmorph.transcription.parameters.ParameterLayout` is p's layout.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from .blocks import Blocks
from .hermite_simpson import hermite_midpoint

#: Hermite–Simpson forms.
FORMS = ("separated", "compressed")


@dataclass(frozen=True)
class Layout:
    """Sizes and (un)packing of ``w``.

    ``nq``: joint-space coordinates (torso first); ``nu``: actuator forces per point (one
    per tail joint, so the first nq − nu coordinates are the torso's, or one per basis
    column with ``synergy``); ``n_intervals``: N; ``dt``: interval width, s; ``form``:
    one of :data:`FORMS`; ``has_accelerations``: ``a`` is a block of z;
    ``acceleration_scale``: w holds a / scale; ``n_lengths``: trailing length variables
    (0 for a fixed design); ``basis``: Φ (2n × 2m, rows as tuples) of a joint-space
    basis of the tail, or None (every joint a coordinate); ``synergy``: u are the
    basis columns' generalised forces (needs ``basis``).
    """

    nq: int
    nu: int
    n_intervals: int
    dt: float
    form: str = "separated"
    has_accelerations: bool = True
    acceleration_scale: float = 1.0
    n_lengths: int = 0
    basis: tuple[tuple[float, ...], ...] | None = None
    synergy: bool = False

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise ValueError(f"transcription must be one of {FORMS}, got {self.form!r}")
        if self.basis is not None and (self.compressed or not self.has_accelerations):
            raise ValueError("a joint-space basis needs the separated form with acceleration variables "
                             "(implicit or momentum dynamics)")
        if self.synergy and self.basis is None:
            raise ValueError("synergy actuation needs a joint-space basis")

    # ------------------------------------------------------------ sizes and blocks
    @property
    def compressed(self) -> bool:
        return self.form == "compressed"

    @property
    def n_points(self) -> int:
        return 2 * self.n_intervals + 1

    @property
    def n_coords(self) -> int:
        """Coordinates stored per point (each of q, v, a): the joint-space nq, or 3 + 2m with a basis."""
        return self.nq if self.basis is None else self.n_torso + len(self.basis[0])

    @property
    def n_torso(self) -> int:
        """Leading unactuated coordinates (the torso's), in joint space and in w alike."""
        return self.nq - (self.nu if self.basis is None else len(self.basis))

    @cached_property
    def coordinate_map(self) -> np.ndarray | None:
        """T (nq, n_coords): joint-space q = T · coordinates (None without a basis: the identity)."""
        if self.basis is None:
            return None
        phi = np.array(self.basis, float)
        T = np.zeros((self.nq, self.n_coords))
        T[: self.n_torso, : self.n_torso] = np.eye(self.n_torso)
        T[self.n_torso :, self.n_torso :] = phi
        return T

    @cached_property
    def stored(self) -> Blocks:
        """z per point as w holds it (with physical a): [q, v, a, u] or [q, v, u]."""
        c = self.n_coords
        if self.has_accelerations:
            return Blocks.of(q=c, v=c, a=c, u=self.nu)
        return Blocks.of(q=c, v=c, u=self.nu)

    @cached_property
    def full(self) -> Blocks:
        """[q, v, a, u] per point, accelerations always present: what the interval function sees."""
        c = self.n_coords
        return Blocks.of(q=c, v=c, a=c, u=self.nu)

    @cached_property
    def state(self) -> Blocks:
        """[q, v]: the Hermite state (its derivative is [v, a])."""
        return self.stored.sub("q", "v")

    @cached_property
    def midpoint(self) -> Blocks:
        """What a compressed midpoint stores: z without the state ([a, u] or [u])."""
        return self.stored.sub(*[name for name in self.stored.names if name not in self.state])

    @cached_property
    def _interval(self) -> Blocks:
        """Compressed form: one interval's record in w, a knot's z then the midpoint's blocks."""
        return Blocks.of(knot=self.nz, midpoint=self.n_mid)

    @property
    def _kept(self) -> slice:
        """Where a compressed midpoint's blocks sit in z."""
        names = self.midpoint.names
        return self.stored.slice(names[0], names[-1])

    @property
    def nz(self) -> int:
        """Variables per point: [q, v, a, u] or [q, v, u]."""
        return self.stored.size

    @property
    def n_mid(self) -> int:
        """Compressed form: variables per midpoint (z without q, v)."""
        return self.midpoint.size

    @property
    def n_grid(self) -> int:
        """Length of w without the lengths."""
        if self.compressed:
            return self.n_intervals * self._interval.size + self.nz
        return self.nz * self.n_points

    @property
    def size(self) -> int:
        return self.n_grid + self.n_lengths

    # ------------------------------------------------------------ numeric
    def _scaled(self, Z: np.ndarray, factor: float, blocks: Blocks | None = None) -> np.ndarray:
        """Point-major rows laid out as ``blocks`` (default ``stored``) with their ``a`` columns × factor."""
        blocks = blocks or self.stored
        if "a" not in blocks or self.acceleration_scale == 1.0:
            return Z
        Z = np.array(Z, float)
        Z[:, blocks.slice("a")] *= factor
        return Z

    def pack(self, q, v, a, u, lengths=None) -> np.ndarray:
        """Point-major values → w (the start, or a bound on every variable).

        ``q, v, a``: (2N+1, n_coords), ``u``: (2N+1, nu), physical; each may also be
        one row (or a scalar) for every point. ``a`` is ignored without acceleration
        variables, ``lengths`` (n,) for a fixed design.
        """
        values = {"q": q, "v": v, "u": u}
        if self.has_accelerations:
            values["a"] = a
        Z = self._scaled(self.stored.place(values, self.n_points), 1.0 / self.acceleration_scale)
        if self.compressed:
            knots, mids = Z[0:-1:2], Z[1::2, self._kept]
            w = np.concatenate([np.hstack([knots, mids]).ravel(), Z[-1]])
        else:
            w = Z.ravel()
        if self.n_lengths:
            lengths = np.asarray(lengths, float)
            if lengths.shape != (self.n_lengths,):
                raise ValueError(f"lengths: shape {lengths.shape}; this layout has {self.n_lengths} length variables")
            w = np.concatenate([w, lengths])
        return w

    def point_rows(self, first, later) -> np.ndarray:
        """(2N+1, k) point-major rows: ``first`` (k,) at the first point (t = 0), ``later`` (k,) at every other point."""
        later = np.asarray(later, float)
        return np.vstack([np.broadcast_to(np.asarray(first, float), later.shape), np.tile(later, (self.n_points - 1, 1))])

    def unpack(self, w, knot_accelerations=None) -> dict:
        """w → dict of point-major ``q, v, u`` and ``a`` (None without acceleration variables), ``lengths``.

        The compressed form recovers the midpoint q, v by Hermite interpolation, which
        needs the knot accelerations: from w, or (without acceleration variables)
        from ``knot_accelerations(K)``, K the (N+1, nz) knot rows.
        """
        w = np.asarray(w, float).ravel()
        if w.size != self.size:
            raise ValueError(f"w has {w.size} entries; this layout has {self.size}")
        nz, n_grid, P = self.nz, self.n_grid, self.stored
        if self.compressed:
            B = w[: n_grid - nz].reshape(self.n_intervals, self._interval.size)
            knots = np.vstack([B[:, self._interval.slice("knot")], w[n_grid - nz : n_grid][None, :]])
            K = self._scaled(knots, self.acceleration_scale)
            Z = np.empty((self.n_points, nz))
            Z[0::2] = K
            Z[1::2, self._kept] = self._scaled(B[:, self._interval.slice("midpoint")], self.acceleration_scale, self.midpoint)
            a_knots = K[:, P.slice("a")] if self.has_accelerations else np.asarray(knot_accelerations(K))
            rates = np.hstack([K[:, P.slice("v")], a_knots])
            Z[1::2, self.state.slice("q", "v")] = self.midpoint_states(K[:, P.slice("q", "v")].T, rates.T).T
        else:
            Z = self._scaled(w[:n_grid].reshape(self.n_points, nz), self.acceleration_scale)
        out = {name: Z[:, P.slice(name)] for name in ("q", "v", "u")}
        out["a"] = Z[:, P.slice("a")] if self.has_accelerations else None
        out["lengths"] = self.lengths(w)
        return out

    def lengths(self, w):
        """The length variables of w (NumPy or CasADi), None for a fixed design."""
        return w[self.n_grid :] if self.n_lengths else None

    # ------------------------------------------------------------ symbolic / shared
    def midpoint_states(self, X_knots, F_knots):
        """(2·n_coords, N+1) knot states [q; v] and derivatives [v; a] → (2·n_coords, N) midpoint states (CasADi or NumPy)."""
        return hermite_midpoint(X_knots[:, :-1], X_knots[:, 1:], F_knots[:, :-1], F_knots[:, 1:], self.dt)

    def _physical(self, Z, blocks: Blocks):
        """Symbolic columns laid out as ``blocks`` whose ``a`` rows hold a / scale → physical a."""
        if "a" not in blocks or self.acceleration_scale == 1.0:
            return Z
        parts = blocks.split(Z)
        parts["a"] = self.acceleration_scale * parts["a"]
        return blocks.column(parts)

    def symbolic_blocks(self, w):
        """Slice a symbolic w (physical accelerations).

        Separated: ``(Z, None)`` with Z the ``stored`` points (nz, 2N+1). Compressed:
        ``(K, M)`` with knot columns K (nz, N+1) and ``midpoint`` columns M (n_mid, N).
        """
        nz, n_grid = self.nz, self.n_grid
        if not self.compressed:
            return self._physical(ca.reshape(w[:n_grid], nz, self.n_points), self.stored), None
        B = ca.reshape(w[: n_grid - nz], self._interval.size, self.n_intervals)
        K = self._physical(ca.horzcat(B[self._interval.slice("knot"), :], w[n_grid - nz : n_grid]), self.stored)
        M = self._physical(B[self._interval.slice("midpoint"), :], self.midpoint)
        return K, M

    def midpoint_points(self, X_mid, M):
        """Compressed form: midpoint states (2·n_coords, N) and ``midpoint`` columns (n_mid, N) → ``stored`` columns (nz, N)."""
        return self.stored.column({**self.state.split(X_mid), **self.midpoint.split(M)})

    def full_points(self, Z, accelerations=None):
        """``stored`` columns (nz, m) → ``full`` columns (3·n_coords + nu, m).

        Without acceleration variables ``accelerations`` (n_coords, m) fill in a.
        """
        if self.has_accelerations:
            return Z
        parts = self.stored.split(Z)
        parts["a"] = accelerations
        return self.full.column(parts)

    def state_and_rate(self, Zf):
        """``full`` columns (·, m) → (states [q; v], their derivatives [v; a]), each (2·n_coords, m)."""
        return Zf[self.full.slice("q", "v"), :], Zf[self.full.slice("v", "a"), :]

    def defect_rows(self, skip_torso_rates: bool = False) -> list[int]:
        """Rows of the state [q; v] that carry Hermite–Simpson defects: all, or all but the torso's rates."""
        v = self.state.slice("v")
        torso_rates = range(v.start, v.start + self.n_torso) if skip_torso_rates else range(0)
        return [r for r in range(self.state.size) if r not in torso_rates]

    def joint(self, Z, full: bool = False) -> dict:
        """Points (columns; ``stored`` or, with ``full``, ``full`` layout) → joint-space ``q, v, a, u`` by name.

        q, v, a: (nq, m), u: (nu, m); ``a`` is None for stored points without
        accelerations. Without a basis the coordinates are the joint space; with one,
        q = T c (and v, a likewise), CasADi.
        """
        parts = (self.full if full else self.stored).split(Z)
        out = {"q": parts["q"], "v": parts["v"], "a": parts.get("a"), "u": parts["u"]}
        if self.basis is not None:
            T = ca.DM(self.coordinate_map)
            out.update({k: ca.mtimes(T, out[k]) for k in ("q", "v", "a") if out[k] is not None})
        return out

    def generalised_forces(self, u):
        """The actuators' generalised forces ``u`` (nu,) in the rows of :meth:`dynamics_rows`: [0 (torso); u] (CasADi SX)."""
        return ca.vertcat(ca.SX.zeros(self.n_torso), u)

    def dynamics_rows(self, tau):
        """Joint-space inverse dynamics ``tau`` (nq,) → the rows that equal :meth:`generalised_forces`: tau itself
        (one motor per joint), or Tᵀ tau (synergy: the basis columns' generalised forces; the constraint torques
        that keep the joints on the basis do no work along it)."""
        return ca.mtimes(ca.DM(self.coordinate_map).T, tau) if self.synergy else tau

    # ------------------------------------------------------------ joint space ↔ coordinates (NumPy)
    def to_joint(self, values: np.ndarray) -> np.ndarray:
        """Point-major coordinates (m, n_coords) → joint space (m, nq)."""
        return values if self.basis is None else np.asarray(values, float) @ self.coordinate_map.T

    def from_joint(self, values: np.ndarray) -> np.ndarray:
        """Point-major joint-space values (m, nq) → the least-squares coordinates (m, n_coords) (starts)."""
        if self.basis is None:
            return values
        return np.linalg.lstsq(self.coordinate_map, np.asarray(values, float).T, rcond=None)[0].T

    def forces_from_joint(self, tau_tail: np.ndarray) -> np.ndarray:
        """Point-major tail torques (m, 2n) → the actuator forces u (m, nu): themselves, or Φᵀ τ (synergy)."""
        if not self.synergy:
            return tau_tail
        return np.asarray(tau_tail, float) @ np.array(self.basis, float)

    def tail(self, joint_values):
        """The tail's part of joint-space values: rows ``n_torso:`` of a (nq,) vector or (nq, m) columns (CasADi or NumPy)."""
        return joint_values[self.n_torso :]

    def coordinate_bound(self, joint_bound: np.ndarray) -> np.ndarray:
        """A per-coordinate bound from a joint-space one (nq,): the same without a basis; with one, the torso's
        bound on the torso coordinates and none on c (the tail's joint-space bounds become rows)."""
        if self.basis is None:
            return joint_bound
        return np.concatenate([joint_bound[: self.n_torso], np.full(self.n_coords - self.n_torso, np.inf)])

    @staticmethod
    def intervals(Z):
        """Columns per point (·, 2N+1) → each interval's (start knots, midpoints, end knots), (·, N) each."""
        return Z[:, 0:-1:2], Z[:, 1::2], Z[:, 2::2]

    @staticmethod
    def interleave(knots, mids):
        """(r, N+1) knot and (r, N) midpoint columns → (r, 2N+1) in time order (CasADi)."""
        r = knots.size1()
        return ca.horzcat(ca.reshape(ca.vertcat(knots[:, :-1], mids), r, 2 * mids.size2()), knots[:, -1])
