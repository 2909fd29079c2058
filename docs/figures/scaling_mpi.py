#!/usr/bin/env python3
"""The MPI stepper's cost model (docs/scaling.md): calibrated on the one-rank
runs of examples/bench_mpi_stepper in scaling_mpi_measured.csv, checked on
its two-rank runs, projected to 1..1024 ranks for 1e4 and 1e5 swimmers.
Writes scaling_mpi.csv (ranks, swimmers, design, seconds per interval,
efficiency, MB per rank) and prints the calibration and the table of
docs/scaling.md.

Usage: python3 docs/figures/scaling_mpi.py [DIR]   (DIR: docs/figures)

One coupling interval on P ranks, N swimmers of 16 particles, n = 16 N:
  clusters  a N / P     their advance and evaluation (a per swimmer, linear),
                        times the imbalance of N / P clusters of unequal cost
  far       F(N)        the far fields: per target as at 100 swimmers times
                        log N / log 100 (the tree's depth); the power law
                        fitted between 16 and 100 swimmers is printed too
  rest      r N         contacts, copies, the shell's update (linear)
  comm      2 allreduce(int) + allgatherv(3 n doubles) + allgatherv(14 n)
Designs:
  allgather   as built: far and rest on every rank for the whole scene
  own         far fields for this rank's targets only (F / P), the rest and
              the all-gathers as built
  halo        halo + multipole reduction: everything / P, a halo of the
              near swimmers, an all-gather of every rank's cell multipoles
              (a fixed octree of the box: the same nodes as the serial tree,
              so no work is added)
Network: latency alpha, bandwidth beta per rank (below); an allreduce or
allgather takes ceil(log2 P) latencies (recursive doubling) and an
allgatherv moves (P - 1) / P of the total to every rank.
"""
import csv
import math
import os
import sys

ALPHA = 2e-6  # s, one message (InfiniBand-class network)
BETA = 5e9  # bytes/s a rank sends or receives (a 100 Gb/s port shared by 2-3 ranks)
NP_SWIMMER = 16
SAMPLE_BYTES = 17 * 8  # a particle's position (3) and sample (14) doubles
CELL_COEFFS = 5 * 165  # multipoles of order 8 of the 4 flow potentials and the magnetic one
NEAR = 1  # halo thickness in lattice spacings (rho < theta D opens the neighbours only)
CV = 0.3  # spread of the clusters' costs (standard deviation / mean): assumed, not measured


def log2c(p):
    return math.ceil(math.log2(p)) if p > 1 else 0


def load(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append({k: float(v) for k, v in r.items()})
    return rows


def calibrate(rows):
    """Per-interval costs of the one-rank runs (CPU seconds, split by the
    profile's wall-clock fractions), averaged over the repeats."""
    cal = {}
    for r in rows:
        if r["ranks"] != 1:
            continue
        n_int = r["exchanges"] / 2
        tot = r["clusters_s"] + r["sample_s"] + r["far_s"]
        frac_rest = max(0.0, 1 - tot / r["wall_s"])
        scale = r["cpu_s"] / n_int
        c = cal.setdefault(int(r["swimmers"]), {"a": [], "far": [], "rest": [], "mb": []})
        c["a"].append(scale * (r["clusters_s"] + r["sample_s"]) / r["wall_s"] / r["swimmers"])
        c["far"].append(scale * r["far_s"] / r["wall_s"])
        c["rest"].append(scale * frac_rest / r["swimmers"])
        c["mb"].append(r["peak_mb"] / r["swimmers"])
    mean = lambda v: sum(v) / len(v)
    return {s: {k: mean(v) for k, v in c.items()} for s, c in cal.items()}


def model(cal):
    (s0, c0), (s1, c1) = sorted(cal.items())
    g = math.log(c1["far"] / c0["far"]) / math.log(s1 / s0)  # printed only
    a = c1["a"]  # per swimmer: the larger scene's (more clusters per rank)
    r = c1["rest"]
    mb = c1["mb"]

    def far(N):
        return c1["far"] * (N / s1) * math.log(N) / math.log(s1)

    def imbalance(N, P):
        """The busiest of P ranks of N / P clusters each: the mean plus
        sqrt(2 ln P) standard deviations of a sum of N / P costs."""
        k = N / P
        return 1 + CV * math.sqrt(2 * math.log(P) / k) if P > 1 else 1.0

    def t(design, N, P):
        n = NP_SWIMMER * N
        comp = a * N / P * imbalance(N, P)
        gathers = 2 * ALPHA * log2c(P) + 2 * ALPHA * log2c(P) + (P - 1) / P * SAMPLE_BYTES * n / BETA
        if design == "allgather":
            return comp + far(N) + r * N + gathers
        if design == "own":
            return comp + far(N) / P + r * N + gathers
        # halo: a cube of N / P swimmers and its shell NEAR spacings thick
        side = (N / P) ** (1 / 3)
        halo_sw = (side + 2 * NEAR) ** 3 - side ** 3 if P > 1 else 0
        halo = 26 * ALPHA * (P > 1) + halo_sw * NP_SWIMMER * SAMPLE_BYTES / BETA
        cells = 2 * ALPHA * log2c(P) + (P - 1) * CELL_COEFFS * 8 / BETA
        return comp + (far(N) + r * N) / P + halo + cells

    def mem(design, N, P):
        """MB per rank: the whole scene, or its share, halo and cells."""
        if design != "halo":
            return mb * N
        side = (N / P) ** (1 / 3)
        halo_sw = (side + 2 * NEAR) ** 3 - side ** 3 if P > 1 else 0
        # the halo's swimmers are their particles' positions and samples only
        return mb * N / P + (halo_sw * NP_SWIMMER * SAMPLE_BYTES + P * CELL_COEFFS * 8) / 1e6

    def traffic(design, N, P):
        """Messages and bytes per rank and interval."""
        n = NP_SWIMMER * N
        if design != "halo":
            return 4 * log2c(P), 8 * log2c(P) + (P - 1) / P * SAMPLE_BYTES * n
        side = (N / P) ** (1 / 3)
        halo_sw = (side + 2 * NEAR) ** 3 - side ** 3 if P > 1 else 0
        return (26 * (P > 1) + 2 * log2c(P),
                halo_sw * NP_SWIMMER * SAMPLE_BYTES + (P - 1) * CELL_COEFFS * 8)

    return g, a, r, mb, far, t, mem, c1["far"] * (1e4 / s1) ** g, traffic


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "docs/figures"
    rows = load(os.path.join(d, "scaling_mpi_measured.csv"))
    cal = calibrate(rows)
    g, a, r, mb, far, t, mem, far_pow, traffic = model(cal)
    print(f"calibration: a = {a:.4g} s per swimmer-interval, far {far(100):.4g} s per interval "
          f"at 100 swimmers, rest = {r:.4g} s per swimmer, {mb:.3g} MB per swimmer; far at 1e4: "
          f"{far(1e4):.4g} s (N log N), {far_pow:.4g} s (the power law N^{g:.3f} of 16-100)")
    # the model against the two-rank runs (on one machine: no network term)
    for s in sorted(cal):
        meas = [x for x in rows if x["swimmers"] == s]
        one = [x["cpu_s"] / (x["exchanges"] / 2) for x in meas if x["ranks"] == 1]
        two = [x["cpu_s"] / (x["exchanges"] / 2) for x in meas if x["ranks"] == 2]
        c = cal[s]
        big = max(x["largest"] for x in meas if x["ranks"] == 2) / (NP_SWIMMER * s)
        pred = c["a"] * s * big + c["far"] + c["rest"] * s
        print(f"{s} swimmers: 1 rank {sum(one) / len(one):.4g} s/interval, 2 ranks measured "
              f"{sum(two) / len(two):.4g}, model {pred:.4g} (the busier rank holds {big:.3f} of "
              f"the particles)")
    # the measured efficiencies at two ranks, for the chart
    with open(os.path.join(d, "scaling_mpi_measured.eff"), "w") as f:
        for s in sorted(cal):
            meas = [x for x in rows if x["swimmers"] == s]
            one = [x["cpu_s"] for x in meas if x["ranks"] == 1]
            two = [x["cpu_s"] for x in meas if x["ranks"] == 2]
            eff = (sum(one) / len(one)) / (2 * sum(two) / len(two))
            f.write("2,%.4f,%d swimmers\n" % (eff, s))
            print(f"{s} swimmers: measured efficiency at 2 ranks {eff:.3f}")
    out = []
    for N in (1e4, 1e5):
        for design in ("allgather", "own", "halo"):
            t1 = t(design, N, 1)
            for k in range(0, 11):
                P = 2 ** k
                tp = t(design, N, P)
                msgs, nbytes = traffic(design, N, P)
                out.append((P, int(N), design, tp, t1 / (P * tp), mem(design, N, P), msgs,
                            nbytes / 1e6))
    with open(os.path.join(d, "scaling_mpi.csv"), "w") as f:
        f.write("ranks,swimmers,design,s_per_interval,efficiency,mb_per_rank,messages,"
                "mb_sent_per_rank\n")
        for row in out:
            f.write("%d,%d,%s,%.6g,%.4f,%.4g,%d,%.4g\n" % row)
    print("| swimmers | ranks | design | s per interval | efficiency | memory per rank (MB) "
          "| messages per rank | MB moved per rank |")
    print("|---|---|---|---|---|---|---|---|")
    for row in out:
        if row[0] in (1, 64, 1024) and not (row[0] == 1 and row[2] != "allgather"):
            print("| %d | %d | %s | %.3g | %.2f | %.3g | %d | %.3g |" % (
                row[1], row[0], row[2], row[3], row[4], row[5], row[6], row[7]))


if __name__ == "__main__":
    main()
