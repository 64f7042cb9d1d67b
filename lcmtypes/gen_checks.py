#!/usr/bin/env python3
"""Generates the pre-decode checkers of the message set from the .lcm files.

usage: gen_checks.py OUTPUT.hpp LIMITS.yaml FILE.lcm...

For every struct, a Checker<T> specialisation whose walk() follows the LCM encoding of T field by
field, exactly as the generated decode reads it, without allocating: fixed fields are skipped,
count members read, every variable count checked against zero, its declared maximum
(LIMITS.yaml) and the bytes left, strings checked against their maximum, the bytes left and
their terminating NUL. A message that passes decodes without the decoder allocating more than a
small multiple of the bytes received.
"""
import re
import sys

PRIMITIVES = {"int8_t": 1, "int16_t": 2, "int32_t": 4, "int64_t": 8, "float": 4, "double": 8,
              "boolean": 1, "byte": 1}
INTEGERS = {"int8_t": 1, "int16_t": 2, "int32_t": 4, "int64_t": 8}


def fail(msg):
    sys.stderr.write("gen_checks.py: error: " + msg + "\n")
    sys.exit(1)


def parse_lcm(path):
    text = open(path, encoding="utf-8").read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    package = ""
    m = re.search(r"\bpackage\s+([A-Za-z_][\w.]*)\s*;", text)
    if m:
        package = m.group(1)
    structs = []
    for sm in re.finditer(r"\bstruct\s+(\w+)\s*\{(.*?)\}", text, flags=re.S):
        name, body = sm.group(1), sm.group(2)
        members = []
        for stmt in body.split(";"):
            stmt = " ".join(stmt.split())
            if not stmt or stmt.startswith("const "):
                continue
            mm = re.fullmatch(r"([\w.]+)\s+(\w+)\s*((?:\[\s*\w+\s*\]\s*)*)", stmt)
            if not mm:
                fail("%s: cannot parse member '%s' of %s" % (path, stmt, name))
            mtype, mname, dims = mm.group(1), mm.group(2), re.findall(r"\[\s*(\w+)\s*\]", mm.group(3))
            if "." in mtype:  # package-qualified
                mpkg, mtype = mtype.rsplit(".", 1)
                if mpkg != package:
                    fail("%s: %s.%s: types of other packages are not supported" % (path, name, mname))
            members.append((mtype, mname, dims))
        structs.append((name, members))
    return package, structs


def parse_limits(path):
    limits, current = {}, None
    for lineno, raw in enumerate(open(path, encoding="utf-8"), 1):
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        if not line.startswith((" ", "\t")):
            m = re.fullmatch(r"(\w+):", line)
            if not m:
                fail("%s:%d: expected 'type:'" % (path, lineno))
            current = m.group(1)
            limits.setdefault(current, {})
        else:
            m = re.fullmatch(r"\s+(\w+):\s*(\d+)", line)
            if not m or current is None:
                fail("%s:%d: expected '  field: integer' under a type" % (path, lineno))
            limits[current][m.group(1)] = int(m.group(2))
    return limits


def main():
    if len(sys.argv) < 4:
        fail("usage: gen_checks.py OUTPUT.hpp LIMITS.yaml FILE.lcm...")
    out_path, limits_path, lcm_paths = sys.argv[1], sys.argv[2], sys.argv[3:]
    limits = parse_limits(limits_path)
    types, package = {}, None
    for p in lcm_paths:
        pkg, structs = parse_lcm(p)
        if package is None:
            package = pkg
        elif pkg != package:
            fail("%s: package %s differs from %s" % (p, pkg, package))
        for name, members in structs:
            types[name] = members
    used_limits = set()

    # Dependency order, minimum and fixed encoded sizes (without the fingerprint).
    order, state = [], {}

    def visit(name, chain):
        if state.get(name) == "done":
            return
        if state.get(name) == "busy":
            fail("recursive types: " + " -> ".join(chain + [name]))
        state[name] = "busy"
        for mtype, _, _ in types[name]:
            if mtype not in PRIMITIVES and mtype != "string":
                if mtype not in types:
                    fail("%s uses the unknown type %s" % (name, mtype))
                visit(mtype, chain + [name])
        state[name] = "done"
        order.append(name)

    for name in sorted(types):
        visit(name, [])

    min_size, fixed_size = {}, {}
    for name in order:
        mn, fixed = 0, True
        for mtype, mname, dims in types[name]:
            const_n, variable = 1, False
            for d in dims:
                if d.isdigit():
                    const_n *= int(d)
                else:
                    variable = True
            if mtype in PRIMITIVES:
                e_min, e_fixed = PRIMITIVES[mtype], True
            elif mtype == "string":
                e_min, e_fixed = 5, False  # int32 length + NUL
            else:
                e_min, e_fixed = min_size[mtype], fixed_size[mtype] is not None
            if variable:
                fixed = False
            else:
                mn += const_n * e_min
            fixed = fixed and e_fixed
        min_size[name] = mn
        fixed_size[name] = mn if fixed else None

    out = []
    w = out.append
    w("// Generated by lcmtypes/gen_checks.py from the .lcm files and lcmtypes/limits.yaml: do not edit.")
    w("#pragma once")
    w("")
    w("#include <cstddef>")
    w("#include <cstdint>")
    w("")
    for name in sorted(types):
        w("#include <%s/%s.hpp>" % (package, name))
    w("")
    w('#include "lcmtypes/encoded_reader.hpp"')
    w("")
    w("namespace glint::lcmtypes {")
    w("")
    w("namespace limits {")
    for name in sorted(limits):
        for field in sorted(limits[name]):
            w("inline constexpr int64_t %s_%s = %d;" % (name, field, limits[name][field]))
    w("}  // namespace limits")
    w("")
    w("template <class Msg>")
    w("struct Checker;  // one specialisation per message type, below")
    w("")
    for name in order:
        members = types[name]
        cpp = "::%s::%s" % (package.replace(".", "::"), name)
        count_members = {d for _, _, dims in members for d in dims if not d.isdigit()}
        w("template <>")
        w("struct Checker<%s> {" % cpp)
        w('  static constexpr const char* kName = "%s";' % name)
        w("  static constexpr std::size_t kMinBytes = %d;  // encoded, without the fingerprint" % min_size[name])
        w("  static constexpr bool kFixedSize = %s;" % ("true" if fixed_size[name] is not None else "false"))
        w("  static bool walk(EncodedReader& r) {")
        if not members:
            w("    (void)r;")
        for mtype, mname, dims in members:
            field = "%s.%s" % (name, mname)
            if mname in count_members:
                if mtype not in INTEGERS or dims:
                    fail("%s: the count %s must be a scalar integer" % (name, mname))
                if mname not in limits.get(name, {}):
                    fail("%s: the count %s has no maximum in %s" % (name, mname, limits_path))
                used_limits.add((name, mname))
                lim = limits[name][mname]
                if lim >= (1 << 31) // 8:
                    fail("%s: the maximum of %s (%d) is beyond what LCM's int arithmetic decodes safely" %
                         (name, mname, lim))
                w("    int64_t %s = 0;" % mname)
                w('    if (!r.readCount(%d, &%s, limits::%s_%s, "%s")) return false;' %
                  (INTEGERS[mtype], mname, name, mname, field))
                continue
            if mtype == "string":
                if mname not in limits.get(name, {}):
                    fail("%s: the string %s has no maximum in %s" % (name, mname, limits_path))
                used_limits.add((name, mname))
            if not dims and mtype in PRIMITIVES:  # one scalar
                w('    if (!r.skipElements(1, %d, "%s")) return false;' % (PRIMITIVES[mtype], field))
                continue
            if not dims:
                w("    {")
                w("      const uint64_t n = 1;")
            else:
                w("    {")
                w("      uint64_t n = 1;")
                for d in dims:
                    if not d.isdigit() and d not in {m for _, m, _ in members}:
                        fail("%s.%s: unknown dimension %s" % (name, mname, d))
                    w("      n *= static_cast<uint64_t>(%s);  // counts are checked: no overflow" % d)
            if mtype in PRIMITIVES:
                w('      if (!r.skipElements(n, %d, "%s")) return false;' % (PRIMITIVES[mtype], field))
            elif mtype == "string":
                w('      if (!r.fitsElements(n, 5, "%s")) return false;' % field)
                w("      for (uint64_t k = 0; k < n; ++k)")
                w('        if (!r.skipString(limits::%s_%s, "%s")) return false;' % (name, mname, field))
            else:
                sub = "Checker<::%s::%s>" % (package.replace(".", "::"), mtype)
                if fixed_size[mtype] is not None:
                    w('      if (!r.skipElements(n, %s::kMinBytes, "%s")) return false;' % (sub, field))
                else:
                    w('      if (!r.fitsElements(n, %s::kMinBytes, "%s")) return false;' % (sub, field))
                    w("      for (uint64_t k = 0; k < n; ++k)")
                    w("        if (!%s::walk(r)) return false;" % sub)
            w("    }")
        w("    return true;")
        w("  }")
        w("};")
        w("")
    w("}  // namespace glint::lcmtypes")
    for name in limits:
        for field in limits[name]:
            if (name, field) not in used_limits:
                fail("%s: %s.%s is neither a count nor a string of that type" % (limits_path, name, field))
    # Counts are at most 2^28 each; more than two variable dimensions could overflow 64 bits.
    for name, members in types.items():
        for mtype, mname, dims in members:
            if sum(1 for d in dims if not d.isdigit()) > 2:
                fail("%s.%s: more than two variable dimensions" % (name, mname))
    text = "\n".join(out) + "\n"
    try:
        if open(out_path, encoding="utf-8").read() == text:
            return
    except OSError:
        pass
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main()
