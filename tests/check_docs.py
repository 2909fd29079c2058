#!/usr/bin/env python3
"""Documentation checks of the default suite.

1. Self-contained: no file under lib, include, examples, tests, docs (nor
   README.md) refers to a model file or a shared directory outside the
   repository; every citation must point into docs/.
2. Links: every relative link and image of docs/**/*.md and README.md names
   an existing file, and every #anchor exists in the page it points to
   (GitHub heading slugs, or an explicit <a id="..."> / <a name="...">).

Usage: check_docs.py SOURCE_ROOT. Prints one line per problem (file:line)
and exits 1 if there is any, 0 otherwise.
"""
import os
import re
import sys

# Spelled in pieces so that this file passes its own check.
FORBIDDEN = [
    (re.compile(r"(?<![A-Za-z0-9_])" + "MOD" + "EL" + r"(?![A-Za-z0-9_])"),
     "cites the model file outside the repository (cite docs/model.md instead)"),
    (re.compile(re.escape(".." + "/shared")), "refers to a directory outside the repository"),
    (re.compile(re.escape("/work" + "/shared")), "refers to a directory outside the repository"),
]
TREES = ["lib", "include", "examples", "tests", "docs"]
FILES = ["README.md"]

LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFDEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
HTML_ANCHOR = re.compile(r"<a\s+[^>]*(?:id|name)\s*=\s*\"([^\"]+)\"", re.IGNORECASE)
FENCE = re.compile(r"^\s{0,3}(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")


def read_text(path):
    """The file's text, or None for a binary (undecodable or NUL-bearing) file."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def walk(root):
    for tree in TREES:
        top = os.path.join(root, tree)
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "__pycache__")
            for name in sorted(filenames):
                yield os.path.join(dirpath, name)
    for name in FILES:
        path = os.path.join(root, name)
        if os.path.isfile(path):
            yield path


def check_forbidden(root, problems):
    for path in walk(root):
        text = read_text(path)
        if text is None:
            continue
        if not any(rx.search(text) for rx, _ in FORBIDDEN):
            continue
        rel = os.path.relpath(path, root)
        for n, line in enumerate(text.splitlines(), 1):
            for rx, why in FORBIDDEN:
                if rx.search(line):
                    problems.append("%s:%d: %s: %s" % (rel, n, why, line.strip()[:120]))


def prose_lines(text):
    """(line number, line) outside fenced code blocks, with inline code removed."""
    fenced = False
    for n, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        yield n, CODE_SPAN.sub("", line)


def slug(heading):
    """GitHub's anchor for a heading: link texts kept, markup and punctuation
    dropped, lower case, spaces to hyphens."""
    t = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    t = t.replace("`", "").strip().lower()
    t = re.sub(r"[^\w\- ]", "", t)
    return t.replace(" ", "-")


_anchor_cache = {}


def anchors(path):
    if path in _anchor_cache:
        return _anchor_cache[path]
    found = set()
    counts = {}
    text = read_text(path) or ""
    fenced = False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        for m in HTML_ANCHOR.finditer(line):
            found.add(m.group(1))
        m = HEADING.match(line)
        if m:
            s = slug(m.group(2))
            k = counts.get(s, 0)
            counts[s] = k + 1
            found.add(s if k == 0 else "%s-%d" % (s, k))
    _anchor_cache[path] = found
    return found


def markdown_pages(root):
    pages = []
    for dirpath, dirnames, filenames in os.walk(os.path.join(root, "docs")):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        pages += [os.path.join(dirpath, f) for f in sorted(filenames) if f.endswith(".md")]
    readme = os.path.join(root, "README.md")
    if os.path.isfile(readme):
        pages.append(readme)
    return pages


def check_links(root, problems):
    root_abs = os.path.abspath(root)
    for page in markdown_pages(root):
        text = read_text(page)
        if text is None:
            continue
        rel = os.path.relpath(page, root)
        for n, line in prose_lines(text):
            targets = [m.group(1) for m in LINK.finditer(line)]
            m = REFDEF.match(line)
            if m:
                targets.append(m.group(1))
            for target in targets:
                if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):
                    continue  # http:, https:, mailto: ...: not checked offline
                path, _, anchor = target.partition("#")
                dest = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                if not os.path.abspath(dest).startswith(root_abs + os.sep):
                    problems.append("%s:%d: link %s leaves the repository" % (rel, n, target))
                    continue
                if not os.path.exists(dest):
                    problems.append("%s:%d: link %s: no such file" % (rel, n, target))
                    continue
                if anchor and dest.endswith(".md") and anchor not in anchors(dest):
                    problems.append("%s:%d: link %s: no anchor #%s in %s"
                                    % (rel, n, target, anchor, os.path.relpath(dest, root)))


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        sys.stderr.write("usage: check_docs.py SOURCE_ROOT\n")
        return 2
    root = argv[1]
    problems = []
    check_forbidden(root, problems)
    check_links(root, problems)
    for p in problems:
        print(p)
    n_pages = len(markdown_pages(root))
    print("%d problem(s); %d pages checked for links" % (len(problems), n_pages))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
