"""tailmorph — how well can a tail rotate a body in mid-air?

Architecture (data flows one way):

    model (body plan, limits, designs, URDF)
      → dynamics (CasADi symbolic, checked against Pinocchio; collision spheres)
      → transcription (Hermite–Simpson) → trajopt (NLP, multi-start, solve, validation, metrics)
      → campaign (specs, SQLite store, local pool / Dask) → stats → reports (papermill)
    specimens (spreadsheets → morphometrics) feed model designs (predict).
"""

from .model import BodyPlan, DesignError, Limits, TailDesign

__version__ = "0.1.0"
__all__ = ["BodyPlan", "DesignError", "Limits", "TailDesign", "__version__"]
