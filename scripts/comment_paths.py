#!/usr/bin/env python3
"""Paths named in the comments of the source files that do not exist.

usage: comment_paths.py [ROOT]

For every comment (// ... or # ...) of a source file (tracked by git, or every one below ROOT), every token that looks like a path
of this tree (room/file.ext, room/sub/file.ext, docs/x.md, ...) is looked up under ROOT (relative
to ROOT, or to the commenting file's folder). A token that is neither is printed as
"file:line: token"; the exit code is 1 when there is one. Placeholders (NAME.yaml, x.hpp) are
passed over.
"""
import os
import re
import subprocess
import sys

SOURCE = re.compile(r"\.(cpp|hpp|h|cc|py|sh|cmake)$|(^|/)CMakeLists\.txt$")
COMMENT = re.compile(r"(//|#)(.*)$")
PATH = re.compile(r"(?<![\w./-])((?:[A-Za-z_][\w.-]*/)+[\w.-]+\.(?:cpp|hpp|h|py|sh|md|txt|yaml|yml|json|lcm|cmake|patch|csv))(?![\w/])")


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    listed = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True)
    if listed.returncode == 0:
        files = listed.stdout.split()
    else:  # not a checkout (a source archive): every file below ROOT but the build folders
        files = [os.path.relpath(os.path.join(d, f), root) for d, subdirs, names in os.walk(root)
                 for f in names if not os.path.relpath(d, root).split(os.sep)[0].startswith("build")]
    tops = {p.split("/", 1)[0] for p in files if "/" in p}
    missing = []
    for rel in files:
        if not SOURCE.search(rel):
            continue
        try:
            lines = open(os.path.join(root, rel), encoding="utf-8", errors="replace").read().splitlines()
        except OSError:
            continue
        for n, line in enumerate(lines, 1):
            if line.lstrip().startswith("#include") or line.lstrip().startswith("# include"):
                continue
            m = COMMENT.search(line)
            if not m:
                continue
            for token in PATH.findall(m.group(2)):
                if token.split("/", 1)[0] not in tops:
                    continue  # not a path of this tree (an installed header, a URL's tail)
                stem = os.path.splitext(os.path.basename(token))[0]
                if stem.isupper() or len(stem) == 1:
                    continue  # a placeholder: config/scenarios/NAME.yaml, estimator/x.hpp
                here = os.path.join(root, os.path.dirname(rel), token)
                if os.path.exists(os.path.join(root, token)) or os.path.exists(here):
                    continue
                missing.append("%s:%d: %s" % (rel, n, token))
    for m in missing:
        print(m)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
