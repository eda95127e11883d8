"""Choosing the answer of a multi-start search: the zero nearest to the reference.

Among the zeros the one nearest to the reference is chosen by the normalised distance (ties go
to the earlier start). A search without a zero reports its lowest-cost point, or the start
itself if that is lower still.
"""

from __future__ import annotations

import numpy as np

from mothbem.equilibrium.multistart import MultistartOutcome
from mothbem.equilibrium.problem import Problem
from mothbem.equilibrium.result import TrimSolution


def pick(
    prob: Problem, found: MultistartOutcome, start: TrimSolution, *, tol: float
) -> tuple[tuple[TrimSolution, ...], TrimSolution]:
    """The zeros (re-checked at the residuals their solves evaluated) and the chosen solution.

    Parameters
    ----------
    prob : Problem
        The search's problem (makes the solutions).
    found : MultistartOutcome
        The driver's runs and zero runs.
    start : TrimSolution
        The untrimmed start, the answer if nothing found is better.
    tol : float
        The zero criterion.

    Returns
    -------
    zeros : tuple of TrimSolution
        The zero runs' end points that are zeros by ``tol``, in start order.
    best : TrimSolution
        The nearest zero; without one, the lowest-cost finite run (or ``start``).
    """
    zeros = tuple(
        z
        for z in (
            prob.solution(
                r.x, tol=tol, start=r.index, evaluations=r.evaluations, residuals=r.residuals
            )
            for r in found.zero_runs
        )
        if z.zero
    )
    if zeros:
        return zeros, min(zeros, key=lambda z: (z.distance, z.start))
    finite = [r for r in found.runs if np.isfinite(r.residuals).all()]
    if not finite:
        return zeros, start
    r = min(finite, key=lambda r: (r.cost, r.index))
    best = prob.solution(
        r.x, tol=tol, start=r.index, evaluations=r.evaluations, residuals=r.residuals
    )
    return zeros, (start if start.cost < best.cost else best)


__all__ = ["pick"]
