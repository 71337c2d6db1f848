"""tailmorph — how well can a tail rotate a body in mid-air?

Architecture (data flows one way, README "Architecture"; tests/test_layers.py keeps it so):

    model (body plan, limits, designs, URDF, joint-space bases) → dynamics (CasADi symbolic, checked
      against Pinocchio; collision, self-clearance) → transcription (Hermite–Simpson, the layout)
      → trajopt (settings, NLP, multi-start, solve, validation, metrics) → campaign (specs, SQLite store,
      local pool / Dask) → stats → specimens → reports (papermill) → predict → cli (typer).
"""

from .model import BodyPlan, DesignError, Limits, TailDesign

__version__ = "0.1.0"
__all__ = ["BodyPlan", "DesignError", "Limits", "TailDesign", "__version__"]
