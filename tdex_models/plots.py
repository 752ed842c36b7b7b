"""PNG figures of the model stages (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def explained_variance(path: Path, ratio: np.ndarray, kept: int) -> Path:
    """Cumulative explained variance of a PCA against the number of components, ``kept`` marked."""
    plt = _pyplot()
    cumulative = np.cumsum(ratio)
    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.plot(np.arange(1, len(cumulative) + 1), cumulative * 100, color="tab:blue")
    ax.axvline(kept, color="tab:red", linestyle="--", label=f"{kept} kept: {cumulative[kept - 1] * 100:.1f} %")
    ax.set(xlabel="components", ylabel="explained variance (%)", title="PCA of raw tactile play data", ylim=(0, 101))
    ax.set_xscale("log")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def loss_curve_png(losses: list[float], kept_epoch: int | None, title: str) -> bytes:
    """PNG bytes of the loss per epoch, the kept epoch (1-based) marked; no matplotlib version in the bytes."""
    import io

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=110)
    epochs = np.arange(1, len(losses) + 1)
    ax.plot(epochs, losses, marker="o", color="tab:blue", label="BYOL loss (epoch mean)")
    if kept_epoch is not None and 1 <= kept_epoch <= len(losses):
        loss = losses[kept_epoch - 1]
        ax.scatter(
            [kept_epoch],
            [loss],
            s=90,
            facecolors="none",
            edgecolors="tab:red",
            zorder=3,
            label=f"kept: epoch {kept_epoch}, loss {loss:.4f}",
        )
    ax.set(xlabel="epoch", ylabel="loss", title=title)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def success_vs_play(path: Path, curves: dict[str, list[tuple[float, float, float, float]]]) -> Path:
    """Success rate against minutes of play per task: points ``(minutes, rate, ci_low, ci_high)``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    for task, points in curves.items():
        x, rate, low, high = (np.array(v) for v in zip(*sorted(points), strict=True))
        ax.errorbar(x, rate * 100, yerr=[(rate - low) * 100, (high - rate) * 100], marker="o", capsize=3, label=task)
    ax.set(
        xlabel="minutes of play (tactile BYOL)",
        ylabel="T-Dex success (%)",
        ylim=(-5, 105),
        title="Play amount (Wilson 95 % intervals)",
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


GROUP_COLOURS = {"policy": "tab:blue", "baseline": "tab:gray", "representation": "tab:orange"}


def grouped_bars(
    path: Path,
    title: str,
    rows: list[str],
    columns: dict[str, list[float]],
    xlabel: str,
    groups: list[str] | None = None,
) -> Path:
    """One panel per column (e.g. error group), one horizontal bar per row (e.g. policy), coloured by group."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(columns), figsize=(4.2 * len(columns), 0.35 * len(rows) + 2), dpi=110)
    axes = np.atleast_1d(axes)
    for ax, (name, values) in zip(axes, columns.items(), strict=True):
        y = np.arange(len(rows))
        colours = [GROUP_COLOURS.get(g, "tab:blue") for g in groups] if groups else "tab:blue"
        ax.barh(y, values, color=colours)
        ax.set_yticks(y, rows if ax is axes[0] else [""] * len(rows))
        ax.invert_yaxis()
        ax.set(title=name, xlabel=xlabel)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
