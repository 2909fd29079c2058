"""The package's ctypes structures have the C headers' layouts: a small C
program compiled against the headers prints each field's offset and each
struct's size, and every one must match. A field added to a public struct in
C without the same change here fails this test instead of corrupting memory."""

import ctypes
import os
import shutil
import subprocess

import pytest

import magswim as ms
from magswim import farfield, stepper, trajectory

STRUCTS = {
    "ms_swimmer_params": ms.SwimmerParams,
    "ms_dimensionless": ms.Dimensionless,
    "ms_field_params": ms.FieldParams,
    "ms_fluid_params": ms.FluidParams,
    "ms_stepper_params": ms.StepperParams,
    "ms_evaluation": stepper._Evaluation,
    "ms_profile": stepper._Profile,
    "ms_farfield_mean": farfield.Mean,
    "ms_trajectory_params": trajectory.TrajectoryParams,
}


def test_structures_match_the_headers(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    build = os.environ.get("MAGSWIM_BUILD_ROOT")
    if not cc or not build:
        pytest.skip("needs a C compiler and MAGSWIM_BUILD_ROOT (meson test sets it)")
    src = os.path.join(os.path.dirname(__file__), "..", "..", "include")
    lines = ["#include <magswim/magswim.h>", "#include <stddef.h>", "#include <stdio.h>",
             "int main(void) {"]
    expected = []
    for cname, py in STRUCTS.items():
        lines.append(f'  printf("{cname} %zu\\n", sizeof({cname}));')
        expected.append(f"{cname} {ctypes.sizeof(py)}")
        for field, _ in py._fields_:
            lines.append(f'  printf("{cname}.{field} %zu\\n", offsetof({cname}, {field}));')
            expected.append(f"{cname}.{field} {getattr(py, field).offset}")
    lines += ["  return 0;", "}"]
    (tmp_path / "layout.c").write_text("\n".join(lines) + "\n")
    exe = tmp_path / "layout"
    subprocess.run([cc, "-std=c11", "-I", src, "-I", os.path.join(build, "include"),
                    str(tmp_path / "layout.c"), "-o", str(exe)], check=True)
    printed = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    assert printed.split("\n")[:-1] == expected
