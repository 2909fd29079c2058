"""The worked example of docs/python.md: the paper's swimmer at the three FCM
levels, period by period, and its shapes over one period, plotted with
matplotlib. Writes python_swimmer.csv and python_swimmer.png into the
directory given (default: this script's). About 5 s on one core.

    PYTHONPATH=build/python python3 docs/figures/python_swimmer.py [DIR]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import magswim as ms  # noqa: E402

PERIODS = 5
SNAPSHOTS = 8  # shapes over the last period


def run(level):
    """U of each period and, for the last one, the bead positions at
    SNAPSHOTS equally spaced times."""
    swimmer_params, field_params = ms.Dimensionless().to_params()
    swimmer, field = ms.Swimmer(swimmer_params), ms.Field(field_params)
    swimmer.place()
    stepper = ms.Stepper(swimmer, field, ms.Fluid.for_swimmers(swimmer, level=level))
    T, L, omega = field.period, swimmer.length, field_params.omega
    x, U, shapes = 0.0, [], []
    for p in range(PERIODS):
        if p == PERIODS - 1:
            for k in range(SNAPSHOTS):
                stepper.advance((p + k / SNAPSHOTS) * T)
                shapes.append(swimmer.positions)
        stepper.advance((p + 1) * T)
        x_end = swimmer.sphere_centre[0]
        U.append((x - x_end) / (T * L * omega))
        x = x_end
    return np.array(U), shapes, swimmer.radii


def main(out_dir):
    levels = ["forces", "torques", "full"]
    results = {lv: run(lv) for lv in levels}
    with open(os.path.join(out_dir, "python_swimmer.csv"), "w") as f:
        f.write("period," + ",".join(f"U_{lv}" for lv in levels) + "\n")
        for p in range(PERIODS):
            f.write(f"{p + 1}," + ",".join(f"{results[lv][0][p]:.7f}" for lv in levels) + "\n")

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5),
                                      gridspec_kw={"width_ratios": [1.5, 1]})
    _, shapes, radii = results["torques"]
    colours = plt.cm.viridis(np.linspace(0, 0.9, SNAPSHOTS))
    for k, (pos, c) in enumerate(zip(shapes, colours)):
        left.plot(pos[:-1, 0], pos[:-1, 1], "o-", ms=3, lw=1, color=c,
                  label=f"t = {PERIODS - 1} T + {k}/{SNAPSHOTS} T")
        left.add_patch(plt.Circle(pos[-1, :2], radii[-1], color=c, fill=False, lw=1))
    left.set_aspect("equal")
    left.set_xlabel("x / a (bead radii)")
    left.set_ylabel("y / a")
    left.set_title("Shapes over period 5 (forces + torques): swims towards -x")
    left.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=4)

    # the first period, from the straight start, is off the scale
    for lv, marker in zip(levels, "osD"):
        U = results[lv][0]
        right.plot(range(2, PERIODS + 1), U[1:], marker + "-", label=f"{lv}: U = {U[-1]:.7f}")
    right.axhline(0.006355, color="k", ls="--", lw=1, label="paper: U = 0.006355")
    right.set_xlabel("field period (period 1, from the start: U = 0.0098-0.0101)")
    right.set_ylabel("U = V / (L omega)")
    right.set_title("Speed per period, planar field (23)")
    right.set_xticks(range(2, PERIODS + 1))
    right.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "python_swimmer.png"), dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
