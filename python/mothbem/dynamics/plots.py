"""Figures of the flight dynamics (matplotlib, no display needed)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np


def _save(fig: Any, path: str | os.PathLike[str] | None) -> None:
    if path is not None:
        fig.savefig(os.fspath(path), dpi=110, bbox_inches="tight")


def plot_stability(stab: Any, path: str | os.PathLike[str] | None = None) -> Any:
    """The eigenvalues in the complex plane, modes named, and each mode's shape (magnitudes of
    the non-dimensional states, phases in the labels).

    Parameters
    ----------
    stab : Stability
    path : path-like, optional
        Save there.

    Returns
    -------
    matplotlib Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 4.6))
    ax, ax2 = fig.subplots(1, 2)
    ev = stab.eigenvalues
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(ev.real, ev.imag, "x", ms=9, mew=2, color="C3")
    for m in stab.modes:
        lam = m.eigenvalue
        ax.annotate(m.name, (lam.real, lam.imag), textcoords="offset points", xytext=(6, 6))
    ax.set_xlabel("Re(lambda), 1/s")
    ax.set_ylabel("Im(lambda), 1/s")
    ax.set_title("eigenvalues (right of the line: unstable)")
    ref = stab.reference
    width = 0.8 / max(len(stab.modes), 1)
    x = np.arange(len(stab.states))
    for k, m in enumerate(stab.modes):
        vals = np.array([abs(m.shape.get(s, 0.0)) / ref.state_scale(s) for s in stab.states])
        ax2.bar(x + k * width, vals, width, label=m.name)
    ax2.set_xticks(x + width * (len(stab.modes) - 1) / 2)
    labels = {"q": "q c/U", "p": "p c/U", "r": "r c/U", "chi": "chi", "roll": "roll"}
    ax2.set_xticklabels([labels.get(s, f"{s}/U") for s in stab.states])
    ax2.set_ylabel("|component| (largest = 1)")
    ax2.set_title("mode shapes")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
    return fig


def plot_simulation(sim: Any, path: str | os.PathLike[str] | None = None) -> Any:
    """The state's time series (wingbeat-resolved and per-wingbeat means) and the path.

    Parameters
    ----------
    sim : Simulation
    path : path-like, optional
        Save there.

    Returns
    -------
    matplotlib Figure
    """
    from matplotlib.figure import Figure

    lateral = len(sim.states) > 4
    fig = Figure(figsize=(13.0, 8.0) if lateral else (10.0, 6.0))
    axes = fig.subplots(3, 4).ravel() if lateral else fig.subplots(2, 3).ravel()
    labels = {"u": "u, m/s", "w": "w, m/s", "q": "q, rad/s", "chi": "chi, deg"}
    labels.update({"v": "v, m/s", "p": "p, rad/s", "r": "r, rad/s", "roll": "roll, deg"})
    for ax, s in zip(axes, sim.states):
        k = 180.0 / np.pi if s in ("chi", "roll") else 1.0
        ax.plot(sim.t, sim.state[:, sim.states.index(s)] * k, lw=0.6, color="0.5")
        ax.plot(sim.wingbeat_t, sim.wingbeat_mean[:, sim.states.index(s)] * k, "o-", ms=2)
        ax.set_xlabel("t, s")
        ax.set_ylabel(labels[s])
    n = len(sim.states)
    axes[n].plot(sim.position[:, 0], -sim.position[:, 2])
    axes[n].set_xlabel("x (forward), m")
    axes[n].set_ylabel("height, m")
    axes[n].set_aspect("equal", adjustable="datalim")
    if lateral:
        axes[n + 1].plot(sim.position[:, 0], sim.position[:, 1])
        axes[n + 1].set_xlabel("x (forward), m")
        axes[n + 1].set_ylabel("y (right), m")
        axes[n + 1].set_aspect("equal", adjustable="datalim")
    status = axes[n + 2] if lateral else axes[n + 1]
    for ax in axes[n + 2 :] if lateral else ():
        ax.axis("off")
    status.axis("off")
    status.text(0.0, 0.5, f"status: {sim.status}\n{sim.message}", fontsize=8, wrap=True)
    fig.tight_layout()
    _save(fig, path)
    return fig


__all__ = ["plot_simulation", "plot_stability"]
