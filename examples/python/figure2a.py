"""The paper's Fig. 2(a) from Python: the displacement density p_X1 for r = 0.6, 0.8,
0.9 and 0.99 (a = b = c = f = 1, eps = 0.01), the paper's averaged theory as lines, the
exact stationary law dashed, and a Monte Carlo of the impacting system as markers.

    pip install ./host/python matplotlib
    python examples/python/figure2a.py fig2a.png           # about a minute on two cores
    python examples/python/figure2a.py fig2a.png --quick   # a few seconds, noisier
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vibro  # noqa: E402

R_FAMILY = [0.6, 0.8, 0.9, 0.99]


def panel(ax, r, colour, quick):
    run = vibro.simulate(
        r=r,
        paths=32 if quick else 200,
        time=500.0 if quick else 2000.0,
        seed=2024,
        outputs=["displacement"],
    )
    hist = run["histograms"]["displacement"]
    centres = 0.5 * (hist["edges"][1:] + hist["edges"][:-1])
    x = np.linspace(0.0, hist["edges"][-1], 200)
    ax.plot(x, vibro.pdf("displacement", x, r=r, theory="paper"), color=colour,
            label=f"r = {r}: paper's theory")
    ax.plot(x, vibro.Model(r=r, theory="exact").pdf("displacement", x), color=colour,
            linestyle="--", linewidth=1)
    shown = hist["counts"] > 0
    ax.plot(centres[shown][::3], hist["density"][shown][::3], "o", color=colour,
            markersize=3, markerfacecolor="none")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the PNG to write")
    parser.add_argument("--quick", action="store_true", help="fewer, shorter paths")
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r, colour in zip(R_FAMILY, ["tab:blue", "tab:orange", "tab:green", "tab:red"]):
        panel(ax, r, colour, args.quick)
    ax.set_xlabel("displacement x1 (from the stop)")
    ax.set_ylabel("p_X1(x1)")
    ax.set_title("Fig. 2(a): displacement PDF, f = 1 (lines: paper, dashes: exact, o: Monte Carlo)",
                 fontsize=9)
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
