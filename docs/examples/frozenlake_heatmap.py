"""The FrozenLake 8×8 heat maps of docs/probability.md.

Three panels on the slippery 8×8 lake: the best probability of getting back
to the start from each cell, the least expected number of steps to do so
(blank where the probability is below 1), and, per cell, the probability of
undoing its riskiest move (the least ``reversibility_probability`` over the
four actions).

Run: ``python docs/examples/frozenlake_heatmap.py [--out PATH]`` (needs
gymnasium, a test extra).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import gymnasium
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import lts
import reversibility as rv

OUT = Path(__file__).resolve().parent.parent / "_static" / "probability" / "frozenlake-8x8.png"


def grids(side: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    env = gymnasium.make("FrozenLake-v1", map_name=f"{side}x{side}", is_slippery=True)
    desc = ["".join(ch.decode() for ch in row) for row in env.unwrapped.desc]
    G = lts.from_gymnasium(env)
    back = rv.return_probability(G, {0})
    time = rv.expected_return_time(G, {0})
    undo = rv.reversibility_probability(G)
    worst: dict[int, float] = {}
    for (s, _), p in undo.items():
        worst[s] = min(p, worst.get(s, 1.0))
    cells = range(side * side)
    P = np.array([back[x] for x in cells]).reshape(side, side)
    T = np.array([time[x] if not math.isinf(time[x]) else np.nan for x in cells])
    W = np.array([worst.get(x, np.nan) for x in cells])
    return P, T.reshape(side, side), W.reshape(side, side), desc


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    P, T, W, desc = grids()
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.6), constrained_layout=True)
    panels = [
        (P, "P[get back to the start]", "viridis", "{:.2f}"),
        (T, "E[steps back] (where P = 1)", "magma_r", "{:.0f}"),
        (W, "P[undo the riskiest move]", "viridis", "{:.2f}"),
    ]
    for ax, (grid, title, cmap, fmt) in zip(axes, panels, strict=True):
        im = ax.imshow(grid, cmap=cmap, vmin=0.0 if "P[" in title else None)
        for r, line in enumerate(desc):
            for c, ch in enumerate(line):
                v = grid[r, c]
                label = ch if np.isnan(v) else f"{ch}\n{fmt.format(v)}"
                light = not np.isnan(v) and (im.norm(v) > 0.6) == (cmap == "viridis")
                color = "black" if light else "white"
                if np.isnan(v):
                    color = "black"
                ax.text(c, r, label, ha="center", va="center", fontsize=7, color=color)
        ax.set_title(title)
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle("FrozenLake 8×8, slippery: S start, F frozen, H hole, G goal")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
