#!/usr/bin/env python3
"""docs/suspension.md reports long runs (minutes to hours) that the default
suite cannot repeat; their numbers are compared here with the CSV files the
runs wrote, committed under docs/figures/, so that a page number is one the
program printed.

A number on the page is marked with an HTML comment after it:

  NUMBER <!-- csv: FILE ROW => EXPR -->

FILE is a CSV of examples/suspension relative to the source root; ROW a
period (the row whose `period` column has that value), `last` (the last row),
or `min` / `max` (over the rows of periods 1 and on: the start, period 0, is
not a measured period); EXPR a column, or `A/B` the ratio of two columns on
the row. The page's number may round the value: they agree within half a unit
of its last digit. An unreadable mark, a missing file, row or column fails.

A repeat of a run, docs/figures/suspension_NAME_swirl.csv (the same command
run again by a later version of the program, which writes more columns),
must agree with docs/figures/suspension_NAME.csv to the last digit in every
column both have, CPU seconds aside, over the periods both reached: the page
combines the two.

Usage: suspension_page.py SOURCE_ROOT
"""
import csv
import glob
import math
import os
import re
import sys

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
MARK = re.compile(r"(" + NUMBER + r")\**\s*<!--\s*csv:\s*(\S+)\s+(\S+)\s*=>\s*([\w/]+)\s*-->")
ANY = re.compile(r"<!--\s*csv:")
CODE_SPAN = re.compile(r"`[^`]*`")


def half_unit(text):
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def value(row, expr):
    parts = expr.split("/")
    if len(parts) == 1:
        return float(row[parts[0]])
    return float(row[parts[0]]) / float(row[parts[1]])


def lookup(root, cache, path, which, expr):
    if path not in cache:
        with open(os.path.join(root, path), newline="", encoding="utf-8") as f:
            cache[path] = list(csv.DictReader(f))
    rows = cache[path]
    if which == "last":
        return value(rows[-1], expr)
    if which in ("min", "max"):
        vals = [value(r, expr) for r in rows if int(r["period"]) >= 1]
        vals = [v for v in vals if not math.isnan(v)]
        return min(vals) if which == "min" else max(vals)
    for r in rows:
        if int(r["period"]) == int(which):
            return value(r, expr)
    raise KeyError(f"no period {which}")


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    root = argv[1]
    page = os.path.join(root, "docs", "suspension.md")
    failures, passed, cache = [], 0, {}
    with open(page, encoding="utf-8") as f:
        lines = f.read().splitlines()
    for i, line in enumerate(lines):
        where = f"docs/suspension.md:{i + 1}"
        text = CODE_SPAN.sub("", line)
        found = MARK.findall(text)
        if len(found) != len(ANY.findall(text)):
            failures.append(f"{where}: a mark that does not read as "
                            f"'NUMBER <!-- csv: FILE ROW => EXPR -->'")
        for shown, path, which, expr in found:
            try:
                v = lookup(root, cache, path, which, expr)
            except (OSError, KeyError, ValueError, ZeroDivisionError) as e:
                failures.append(f"{where}: {path} {which} {expr}: {e!r}")
                continue
            if abs(v - float(shown)) <= half_unit(shown) * (1 + 1e-9):
                passed += 1
            else:
                failures.append(f"{where}: {path} {which} {expr} is {v:.9g}, the page says {shown}")
    for rep in sorted(glob.glob(os.path.join(root, "docs", "figures", "suspension_*_swirl.csv"))):
        orig = rep[: -len("_swirl.csv")] + ".csv"
        with open(rep, newline="", encoding="utf-8") as f:
            a = list(csv.DictReader(f))
        with open(orig, newline="", encoding="utf-8") as f:
            b = {r["period"]: r for r in csv.DictReader(f)}
        for r in a:
            o = b.get(r["period"])
            if o is None:
                failures.append(f"{rep}: period {r['period']} is not in {orig}")
                continue
            for k in r:
                if k in o and k != "cpu_s" and r[k] != o[k]:
                    failures.append(f"{rep}: period {r['period']} {k} = {r[k]}, {orig} has {o[k]}")
        print(f"{os.path.basename(rep)}: {len(a)} rows as in {os.path.basename(orig)}")
    for f in failures:
        print("FAIL", f)
    print(f"{passed} numbers checked against {len(cache)} CSV files, {len(failures)} failures")
    if passed == 0:
        print("FAIL no marked numbers on docs/suspension.md")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
