#!/usr/bin/env python3
"""The example programs' command lines, run for real: each bad command line
below is refused at once (exit status 2, before any computation), with a
message on stderr that names the bad option or value; every program answers
--help and --version with status 0.

Usage: cli_check.py PROGRAM...   (the built programs; meson passes them)
"""
import os
import subprocess
import sys
import time

# (program, arguments, text the message must contain)
BAD = [
    ("swim", ["-xyz"], "'-xyz'"),
    ("swim", ["--tol=abc"], "'abc'"),
    ("swim", ["--N=0"], "--N"),
    ("swim", ["--stepper=explicit"], "--dt"),
    ("swim", ["stray"], "'stray'"),
    ("swim", ["--output-every=5"], "'--output-every'"),
    ("swim", ["--frames-per-period=5"], "--output"),
    ("swim", ["--output=run", "--frames-per-period=0"], "'0'"),
    ("swim", ["--output=run.xyz", "--output-format=vtp"], "--output-format=vtp"),
    ("swim", ["--output=run", "--output-fields=moments,spin"], "'spin'"),
    ("fig1_speed_vs_sp", ["--sp=1,,2"], "'1,,2'"),
    ("fig1_speed_vs_sp", ["--sp=2,2"], "'2,2'"),
    ("fig1_speed_vs_sp", ["--levels=forces,bogus"], "bogus"),
    ("accuracy_chart", ["stray"], "'stray'"),
    ("accuracy_chart", ["--periodic-point=7"], "'7'"),
    ("accuracy_chart", ["--reference-only", "--periodic"], "--reference-only"),
    ("bench_stepper", ["stray"], "'stray'"),
    ("bench_stepper", ["--rounds=0"], "--rounds"),
    ("stability_map", ["stray"], "'stray'"),
    ("stability_map", ["--resolution=1"], "--resolution"),
    ("bench_fcm", ["abc"], "'abc'"),
    ("bench_fcm", ["0"], "'0'"),
    ("bench_fcm", ["0.1", "extra"], "'extra'"),
    ("bench_parallel", ["abc"], "'abc'"),
    ("bench_parallel", ["2x"], "'2x'"),
    ("bench_spectral", ["--nmax", "abc"], "'abc'"),
    ("bench_spectral", ["--only", "nope"], "'nope'"),
    ("bench_spectral", ["a.csv", "b.csv"], "'b.csv'"),
    ("bench_forces", ["stray"], "'stray'"),
    ("bench_units", ["stray"], "'stray'"),
    ("bench_units", ["--custom=1,0.2"], "--custom"),
    ("bench_units", ["--units=paper,,si"], "'paper,,si'"),
    ("fig2_side_planar", ["--sep=20,,30"], "'20,,30'"),
    ("fig3_side_rotating_snapshots", ["--sep=14,20"], "'14,20'"),
    ("fig4_side_rotating", ["--window=3"], "'3'"),
    ("fig6_consecutive_snapshots", ["--snapshots=0"], "'0'"),
    ("fig6_consecutive_snapshots", ["--trajectory="], "--trajectory"),
    ("fig7_consecutive", ["--jobs=0"], "'0'"),
    ("fig8_no_magnetic", ["--level=bogus"], "'bogus'"),
    ("fig9_planar_dipole", ["--samples=7"], "'7'"),
    ("fig10_rotating_dipole", ["stray"], "'stray'"),
    ("swarm_accuracy", ["--swimmers=2.5"], "--swimmers"),
    ("swarm_accuracy", ["--orders=4,13"], "--orders"),
    ("swarm_pairs", ["--window=3"], "'3'"),
    ("swarm_pairs", ["--figs=fig5"], "fig5"),
    ("suspension", ["--swimmers=0"], "--swimmers"),
    ("suspension", ["--density=-1"], "--density"),
    ("suspension", ["--spread=200"], "--spread"),
    ("suspension", ["--samples=2"], "--samples"),
    ("suspension", ["--region=cube"], "'cube'"),
    ("suspension", ["--backend=periodic"], "--region=box"),
]

# A refusal is immediate; a run that started would take minutes. The bound
# leaves room for a loaded machine and for sanitizer or valgrind builds.
LIMIT_S = 20


def run(path, args):
    t0 = time.monotonic()
    p = subprocess.run([path] + args, capture_output=True, text=True, timeout=LIMIT_S,
                       stdin=subprocess.DEVNULL)
    return p, time.monotonic() - t0


def main(argv):
    progs = {os.path.basename(p): p for p in argv[1:]}
    failures = []
    checked = 0
    for name, args, needle in BAD:
        if name not in progs:
            failures.append(f"{name}: not given to the check")
            continue
        cmd = " ".join([name] + args)
        try:
            p, dt = run(progs[name], args)
        except subprocess.TimeoutExpired:
            failures.append(f"{cmd}: still running after {LIMIT_S} s (a run started)")
            continue
        checked += 1
        if p.returncode != 2:
            failures.append(f"{cmd}: exit status {p.returncode}, want 2")
        if needle not in p.stderr:
            failures.append(f"{cmd}: message {p.stderr.strip()!r} does not name {needle}")
        if p.stdout:
            failures.append(f"{cmd}: printed on stdout: {p.stdout.strip()[:200]!r}")
        print(f"ok {cmd}: {p.stderr.strip()} ({dt:.2f} s)")
    for name, path in sorted(progs.items()):
        for flag, want in (("--help", "usage: " + name), ("--version", "libmagswim")):
            p, _ = run(path, [flag])
            checked += 1
            if p.returncode != 0 or want not in p.stdout:
                failures.append(f"{name} {flag}: status {p.returncode}, stdout {p.stdout[:200]!r}")
    for f in failures:
        print("FAIL", f)
    print(f"{checked} command lines, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
