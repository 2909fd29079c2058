#!/usr/bin/env python3
"""The documentation check: every number a page shows beside a command that
prints it is compared with what the command prints now, so that a changed
default or a changed result fails a test instead of leaving a page wrong.

Pages (README.md, docs/*.md, docs/figures/*.md) mark what is checked with an
HTML comment, which does not show when the page is rendered:

  * `<!-- check -->` on the line before a code block: every line of the
    block of the form `COMMAND  # ... KEY = NUMBER ...` is run, and NUMBER
    compared with the value COMMAND prints as `KEY = value`.
  * `NUMBER <!-- check: COMMAND => KEY -->` anywhere in a line (a table
    cell, a sentence): the number just before the comment (bold allowed) is
    compared with the KEY that COMMAND prints.

COMMAND is a program of build/examples with its arguments
(`build/examples/swim --level=torques` or `swim --level=torques`). The page's
number may round the printed one: they agree when they differ by at most
half a unit of the page's last digit. A mark that cannot be read and a
command that fails or does not print KEY fail the check. Each command runs
once however often it is cited, in a scratch directory.

Usage: doc_check.py SOURCE_ROOT PROGRAM...   (meson passes the built programs)
"""
import glob
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
INLINE = re.compile(r"(" + NUMBER + r")\**\s*<!--\s*check:\s*(.+?)\s*=>\s*(\w+)\s*-->")
BLOCK_MARK = re.compile(r"^\s*<!--\s*check\s*-->\s*$")
ANY_MARK = re.compile(r"<!--\s*check")
CODE_SPAN = re.compile(r"`[^`]*`")
KEY_VALUE = re.compile(r"\b(\w+)\s*=\s*(" + NUMBER + r")")

# One command's run may take a while under sanitizers or valgrind.
TIMEOUT_S = 1200


def half_unit(text):
    """Half a unit of the last digit written in text (a number)."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


class Checker:
    def __init__(self, root, programs):
        self.root = root
        self.programs = programs
        self.cache = {}
        self.failures = []
        self.passed = 0

    def run(self, command):
        """The key = value lines COMMAND prints, or None after a failure."""
        if command in self.cache:
            return self.cache[command]
        words = shlex.split(command)
        name = os.path.basename(words[0])
        out = None
        if name not in self.programs:
            self.failures.append(f"{command}: {name} is not a built example program")
        else:
            env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
            t0 = time.monotonic()
            # in a scratch directory: a checked command must not write into the tree
            with tempfile.TemporaryDirectory() as scratch:
                try:
                    p = subprocess.run([self.programs[name]] + words[1:], cwd=scratch, env=env,
                                       capture_output=True, text=True, timeout=TIMEOUT_S,
                                       stdin=subprocess.DEVNULL)
                except subprocess.TimeoutExpired:
                    p = None
            if p is None:
                self.failures.append(f"{command}: still running after {TIMEOUT_S} s")
            elif p.returncode != 0:
                self.failures.append(f"{command}: exit status {p.returncode}: "
                                     f"{p.stderr.strip()[-300:]}")
            else:
                out = {}
                for line in p.stdout.splitlines():
                    k, sep, v = line.partition(" = ")
                    if sep:
                        out.setdefault(k.strip(), v.split()[0] if v.split() else "")
                print(f"# ran {command} ({time.monotonic() - t0:.1f} s)")
        self.cache[command] = out
        return out

    def compare(self, where, command, key, shown):
        out = self.run(command)
        if out is None:
            self.failures.append(f"{where}: {command} => {key}: the command failed")
            return
        if key not in out:
            self.failures.append(f"{where}: {command} printed no '{key} = ...'")
            return
        try:
            printed = float(out[key])
        except ValueError:
            self.failures.append(f"{where}: {command}: {key} = {out[key]} is not a number")
            return
        if abs(printed - float(shown)) <= half_unit(shown) * (1 + 1e-9):
            self.passed += 1
            print(f"ok {where}: {command} => {key} = {out[key]} (page {shown})")
        else:
            self.failures.append(f"{where}: {command} prints {key} = {out[key]}, "
                                 f"the page says {shown}")

    def block_line(self, where, line):
        code, hash_, comment = line.strip().partition("#")
        m = KEY_VALUE.search(comment)
        if not code.strip() or not hash_ or not m:
            self.failures.append(f"{where}: a checked block's line without "
                                 f"'command  # KEY = NUMBER': {line.strip()!r}")
            return
        self.compare(where, code.strip(), m.group(1), m.group(2))

    def page(self, path):
        rel = os.path.relpath(path, self.root)
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            where = f"{rel}:{i + 1}"
            if BLOCK_MARK.match(line):
                j = i + 1
                while j < len(lines) and not lines[j].strip():
                    j += 1
                block = []
                if j < len(lines) and lines[j].lstrip().startswith("```"):
                    j += 1
                    while j < len(lines) and not lines[j].lstrip().startswith("```"):
                        block.append((j, lines[j]))
                        j += 1
                else:
                    while j < len(lines) and lines[j].startswith("    "):
                        block.append((j, lines[j]))
                        j += 1
                if not block:
                    self.failures.append(f"{where}: <!-- check --> not followed by a code block")
                for k, code in block:
                    if code.strip():
                        self.block_line(f"{rel}:{k + 1}", code)
                i = j
                continue
            text = CODE_SPAN.sub("", line)  # a mark quoted in `...` is text about marks
            found = INLINE.findall(text)
            for shown, command, key in found:
                self.compare(where, command, key, shown)
            if len(found) != len(ANY_MARK.findall(text)):
                self.failures.append(f"{where}: a check mark that does not read as "
                                     f"'NUMBER <!-- check: COMMAND => KEY -->'")
            i += 1


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    root = argv[1]
    programs = {os.path.basename(p): os.path.abspath(p) for p in argv[2:]}
    pages = [os.path.join(root, "README.md")]
    pages += sorted(glob.glob(os.path.join(root, "docs", "*.md")))
    pages += sorted(glob.glob(os.path.join(root, "docs", "figures", "*.md")))
    c = Checker(root, programs)
    t0 = time.monotonic()
    for p in pages:
        c.page(p)
    for f in c.failures:
        print("FAIL", f)
    print(f"{c.passed} numbers checked on {len(pages)} pages, {len(c.cache)} commands run, "
          f"{len(c.failures)} failures, {time.monotonic() - t0:.1f} s")
    if c.passed == 0:
        print("FAIL no checked numbers found: the marks are gone?")
        return 1
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
