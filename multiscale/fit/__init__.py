"""Inferring the paper's cell: the ring shape whose packings give the reported phi.

:mod:`.targets` holds the paper's numbers, :mod:`.evaluate` measures one shape (an
enumeration per disk count, cached chunk by chunk), :mod:`.search` runs the
derivative-free fit over the joints' spacing and offset (the radii follow from the
single-disk packing fractions, :func:`multiscale.geometry.shape.sized`).
"""

from multiscale.fit.evaluate import Densest, Evaluation, EvaluationSettings, evaluate_points
from multiscale.fit.search import FitResult, FitSettings, fit_cell
from multiscale.fit.targets import PaperTargets

__all__ = ["Densest", "Evaluation", "EvaluationSettings", "FitResult", "FitSettings",
           "PaperTargets", "evaluate_points", "fit_cell"]
