"""Animation of a solution: torso box and tail links in 3D, the target torso as a dashed ghost.

Writes a GIF with matplotlib's Pillow writer (no ffmpeg needed).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from ..model.config import BodyPlan  # noqa: E402
from ..trajopt.record import SolutionRecord, as_record  # noqa: E402
from .figures import _setup_3d, draw_box, rotation_ypr, tail_polyline  # noqa: E402


def load_solution_json(path: str | Path) -> SolutionRecord:
    """Read ``tailmorph solve --json`` output (:meth:`SolutionRecord.to_dict`) into its :class:`SolutionRecord`.

    Raises
    ------
    ValueError
        Not a readable solution JSON, or the solve failed (no trajectory to animate).
    """
    path = Path(path)
    try:
        d = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a readable solution JSON ({exc})") from exc
    if not isinstance(d, dict) or not d.get("success") or (d.get("grid") or {}).get("q") is None:
        status = d.get("status") if isinstance(d, dict) else None
        raise ValueError(f"{path}: the solve failed ({status}); there is no trajectory to animate")
    try:
        return SolutionRecord.from_dict(d)
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable solution JSON ({exc})") from exc


def animate(sol, output: str | Path, fps: int = 25, frames: int = 63, body: BodyPlan | None = None, dpi: int = 80) -> Path:
    """Write a GIF of ``sol`` (a :class:`SolutionRecord` or the solve JSON) to ``output``; returns the path.

    ``body``: default the record's own body plan (``record.body``).
    """
    sol = as_record(sol)
    body = body or sol.body
    t, q, tgt = sol.t, sol.q, sol.target
    idx = np.linspace(0, len(t) - 1, frames).round().astype(int)
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(111, projection="3d")

    def draw(k):
        ax.cla()
        i = idx[k]
        r, p, y = tgt[i]
        draw_box(ax, body.torso_box, rotation_ypr(y, p, r), colour="0.6", alpha=0.7, ls="--")
        draw_box(ax, body.torso_box, rotation_ypr(*q[i, :3]), colour="C0", lw=1.5)
        pts = tail_polyline(q[i], sol.lengths, body)
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color="C3", lw=2.5, ms=3)
        _setup_3d(ax, 1.4)
        ax.set_title(f"{sol.title}\nt = {t[i]:.3f} s (dashed: target torso)", fontsize=8)
        return []

    anim = FuncAnimation(fig, draw, frames=len(idx), blit=False)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    anim.save(str(output), writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    return output
