#!/usr/bin/env python3
"""docs/swarm_accuracy.md shows tables of runs that take minutes to an hour
(examples/swarm_accuracy, examples/swarm_pairs); the default suite cannot
repeat them, so each table is compared here with the CSV the run wrote,
committed under docs/figures/.

A table is marked by an HTML comment on the line before it:

  <!-- table: FILE KEY,KEY,... | COLUMN,COLUMN,... -->

FILE is a CSV relative to the source root. The table's cells are, in order,
the KEY columns, which find the CSV row (text equal, or numbers equal), then
the COLUMN values, each within half a unit of the page's last digit (bold
allowed; `nan` matches a missing value). A table row that finds no CSV row
or more than one, a cell that does not match, an unreadable mark or a
missing file or column fails. Every marked table must have rows.

Usage: swarm_accuracy_page.py SOURCE_ROOT
"""
import csv
import math
import os
import re
import sys

MARK = re.compile(r"^\s*<!--\s*table:\s*(\S+)\s+([\w,]+)\s*\|\s*([\w,]+)\s*-->\s*$")
ANY = re.compile(r"<!--\s*table:")
PAGE = os.path.join("docs", "swarm_accuracy.md")


def half_unit(text):
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def same_key(page, value):
    a, b = as_number(page), as_number(value)
    if a is not None and b is not None:
        return a == b
    return page == value


def cells(line):
    return [c.strip().strip("*").strip() for c in line.strip().strip("|").split("|")]


def check_table(root, where, mark, rows, failures):
    path, keys, cols = mark.group(1), mark.group(2).split(","), mark.group(3).split(",")
    try:
        with open(os.path.join(root, path), encoding="utf-8") as f:
            data = list(csv.DictReader(f))
    except OSError as e:
        failures.append(f"{where}: {path}: {e}")
        return 0
    for name in keys + cols:
        if data and name not in data[0]:
            failures.append(f"{where}: {path} has no column {name}")
            return 0
    checked = 0
    for lineno, line in rows:
        c = cells(line)
        if len(c) != len(keys) + len(cols):
            failures.append(f"{PAGE}:{lineno}: {len(c)} cells, the mark names "
                            f"{len(keys) + len(cols)}")
            continue
        found = [r for r in data if all(same_key(c[i], r[k]) for i, k in enumerate(keys))]
        if len(found) != 1:
            failures.append(f"{PAGE}:{lineno}: {len(found)} rows of {path} match {c[:len(keys)]}")
            continue
        for j, name in enumerate(cols):
            shown, value = c[len(keys) + j], found[0][name]
            if shown.lower() == "nan":
                ok = as_number(value) is None or math.isnan(float(value))
            else:
                s, v = as_number(shown), as_number(value)
                ok = s is not None and v is not None and abs(s - v) <= half_unit(shown) * (1 + 1e-9)
            if not ok:
                failures.append(f"{PAGE}:{lineno}: {name} = {value} in {path}, the page says {shown}")
            checked += 1
    return checked


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    root = argv[1]
    with open(os.path.join(root, PAGE), encoding="utf-8") as f:
        lines = f.read().splitlines()
    failures, checked, tables = [], 0, 0
    i = 0
    while i < len(lines):
        if ANY.search(lines[i]):
            m = MARK.match(lines[i])
            where = f"{PAGE}:{i + 1}"
            if not m:
                failures.append(f"{where}: a table mark that does not read as "
                                f"'<!-- table: FILE KEYS | COLUMNS -->'")
                i += 1
                continue
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            rows = []
            # the header and the |---| line, then the rows
            j += 2
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                rows.append((j + 1, lines[j]))
                j += 1
            if not rows:
                failures.append(f"{where}: no table rows after the mark")
            checked += check_table(root, where, m, rows, failures)
            tables += 1
            i = j
            continue
        i += 1
    for f in failures:
        print("FAIL", f)
    print(f"{checked} numbers checked in {tables} tables, {len(failures)} failures")
    if tables == 0:
        print("FAIL no marked tables: the marks are gone?")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
