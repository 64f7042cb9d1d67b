#!/usr/bin/env python3
"""The layers inside a room: a library may include its own headers and those of the layers below
it, never one above (cmake/GlintRooms.cmake, glint_layers()).

usage: check_layers.py SOURCE_DIR ROOM MANIFEST

MANIFEST: one line per library, lowest layer first: "library<TAB>source;source;...". A header
belongs to the layer that compiles the .cpp of the same name; a header with no .cpp needs the
highest layer of what it includes (followed through other headers of the room). A file of layer k
that includes, directly or through such headers, a header needing a layer above k is refused:
each such include is named, and the exit code is 1.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def main():
    source_dir, room, manifest = sys.argv[1], sys.argv[2], sys.argv[3]
    layers = []
    for line in open(manifest, encoding="utf-8"):
        if line.strip():
            name, sources = line.rstrip("\n").split("\t", 1)
            files = [s if os.path.isabs(s) else os.path.join(source_dir, room, s) for s in sources.split(";") if s]
            layers.append((name, [os.path.relpath(f, source_dir) for f in files]))
    owner = {}  # room-relative header ("estimator/x.hpp") -> layer index
    files_of = []
    for k, (_, sources) in enumerate(layers):
        own = []
        for src in sources:
            own.append(src)
            header = os.path.splitext(src)[0] + ".hpp"
            if os.path.exists(os.path.join(source_dir, header)):
                owner.setdefault(header, k)
                own.append(header)
        files_of.append(own)

    includes_cache = {}

    def includes(path):
        if path not in includes_cache:
            try:
                text = open(os.path.join(source_dir, path), encoding="utf-8", errors="replace").read()
            except OSError:
                text = ""
            includes_cache[path] = [h for h in INCLUDE.findall(text) if h.startswith(room + "/")]
        return includes_cache[path]

    need_cache = {}

    def need(header, chain=()):
        """The lowest layer that may include header, and the chain that makes it so."""
        if header in need_cache:
            return need_cache[header]
        if header in chain:
            return -1, ()
        best = (owner.get(header, -1), (header,) if header in owner else ())
        for inc in includes(header):
            k, why = need(inc, chain + (header,))
            if k > best[0]:
                best = (k, (header,) + why)
        need_cache[header] = best
        return best

    problems = []
    for k, (name, _) in enumerate(layers):
        for f in files_of[k]:
            for inc in includes(f):
                needed, why = need(inc)
                if needed > k:
                    problems.append("%s (layer %s) includes %s%s, which needs layer %s above it" % (
                        f, name, inc, " (through " + " -> ".join(why[1:]) + ")" if len(why) > 1 else "",
                        layers[needed][0]))
    for p in problems:
        print("check_layers: " + p)
    if problems:
        print("check_layers: %d upward include(s) in %s: a layer may include only its own headers and those below" %
              (len(problems), room))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
