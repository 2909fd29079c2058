"""docs/python.md: the ten-line example prints what the page says, which is
what the C program prints for the same scene; the worked example's chart
script runs and writes its table."""

import csv
import os
import re
import subprocess
import sys

import pytest

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs")
PAGE = open(os.path.join(DOCS, "python.md")).read()


def run_python(code_or_path, *args):
    argv = [sys.executable] + (["-c", code_or_path] if "\n" in code_or_path else
                               [code_or_path]) + list(args)
    return subprocess.run(argv, capture_output=True, text=True, check=True, timeout=600).stdout


def page_speed():
    example = re.search(r"## The paper's swimmer in ten lines\n\n```python\n(.*?)```\n\nprints\n\n"
                        r"    (U = [0-9.]+)\n", PAGE, re.S)
    assert example, "the example and its output line are not where the page had them"
    return example.group(1), example.group(2)


def test_ten_line_example_prints_the_page():
    code, shown = page_speed()
    assert len(code.strip().splitlines()) <= 10
    printed = run_python(code).strip()
    # the same library on the same scene: the same digits (one unit of the
    # last printed digit allowed for another compiler's or BLAS's roundings)
    assert abs(float(printed.split("=")[1]) - float(shown.split("=")[1])) <= 1e-7, printed


def test_ten_line_example_is_the_c_program():
    swim = os.path.join(os.environ.get("MAGSWIM_BUILD_ROOT", ""), "examples", "swim")
    if not os.access(swim, os.X_OK):
        pytest.skip("examples not built (-Dexamples=false)")
    out = subprocess.run([swim, "--level=torques", "--quiet"], capture_output=True,
                         text=True, timeout=600).stdout
    c_line = next(line for line in out.splitlines() if line.startswith("U = "))
    code, _ = page_speed()
    # the same computation through two front ends: equal to every printed digit
    assert run_python(code).strip() == c_line


def test_worked_example_writes_the_page_numbers(tmp_path):
    pytest.importorskip("matplotlib")
    run_python(os.path.join(DOCS, "figures", "python_swimmer.py"), str(tmp_path))
    assert (tmp_path / "python_swimmer.png").stat().st_size > 10000
    rows = list(csv.DictReader(open(tmp_path / "python_swimmer.csv")))
    last = rows[-1]
    # the page quotes the settled speeds of the three levels
    for level in ("forces", "torques", "full"):
        assert last[f"U_{level}"] in PAGE, level
    # settled: the last two periods agree to the C program's criterion, 1e-4
    for level in ("forces", "torques", "full"):
        a, b = float(rows[-2][f"U_{level}"]), float(last[f"U_{level}"])
        assert abs(a - b) <= 1e-4 * abs(b)
