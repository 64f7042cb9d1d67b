"""The message layouts (from the .lcm files) and their maxima (limits.yaml), and the generated
Python classes (lcm-gen -p, package glint).

The layouts drive the pre-decode check (checks.py) and the flattening into tables (frames.py).
They are read from glint/definitions/ beside the generated classes (the build copies the .lcm
files and limits.yaml there), else from $GLINT_LCMTYPES_DIR, else from the source tree's
lcmtypes/.
"""
import importlib
import os
import re
import sys

PRIMITIVE_BYTES = {"int8_t": 1, "int16_t": 2, "int32_t": 4, "int64_t": 8, "float": 4, "double": 8,
                   "boolean": 1, "byte": 1}
INTEGER_BYTES = {"int8_t": 1, "int16_t": 2, "int32_t": 4, "int64_t": 8}
STRING_MIN_BYTES = 5  # int32 length + the NUL

_SOURCE_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


class Member:
    __slots__ = ("type", "name", "dims", "is_count")

    def __init__(self, mtype, name, dims):
        self.type, self.name, self.dims, self.is_count = mtype, name, dims, False

    @property
    def variable(self):
        return any(not d.isdigit() for d in self.dims)


class Struct:
    """One message type: members in encoding order, minimum and fixed encoded sizes (without
    the fingerprint; fixed_bytes None when the size varies)."""

    def __init__(self, name, members):
        self.name, self.members = name, members
        self.min_bytes, self.fixed_bytes = 0, None
        self.limits = {}


class Layouts:
    def __init__(self, structs, limits):
        self.structs = structs
        for name, limit in limits.items():
            if name in structs:
                structs[name].limits = dict(limit)
        for s in self._dependency_order():
            self._sizes(s)
            counts = {d for m in s.members for d in m.dims if not d.isdigit()}
            for m in s.members:
                m.is_count = m.name in counts
                if (m.is_count or m.type == "string") and m.name not in s.limits:
                    raise ValueError("%s.%s has no maximum in limits.yaml" % (s.name, m.name))

    def _dependency_order(self):
        order, done = [], set()

        def visit(name):
            if name in done:
                return
            done.add(name)
            for m in self.structs[name].members:
                if m.type not in PRIMITIVE_BYTES and m.type != "string":
                    if m.type not in self.structs:
                        raise ValueError("%s uses the unknown type %s" % (name, m.type))
                    visit(m.type)
            order.append(self.structs[name])

        for name in sorted(self.structs):
            visit(name)
        return order

    def _sizes(self, s):
        min_bytes, fixed = 0, True
        for m in s.members:
            n = 1
            for d in m.dims:
                n = n * int(d) if d.isdigit() else n
            if m.type in PRIMITIVE_BYTES:
                e_min, e_fixed = PRIMITIVE_BYTES[m.type], True
            elif m.type == "string":
                e_min, e_fixed = STRING_MIN_BYTES, False
            else:
                sub = self.structs[m.type]
                e_min, e_fixed = sub.min_bytes, sub.fixed_bytes is not None
            if m.variable:
                fixed = False
            else:
                min_bytes += n * e_min
            fixed = fixed and e_fixed
        s.min_bytes = min_bytes
        s.fixed_bytes = min_bytes if fixed else None


def parse_lcm(text):
    """[(struct name, [Member])] of one .lcm file (constants skipped)."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    out = []
    for sm in re.finditer(r"\bstruct\s+(\w+)\s*\{(.*?)\}", text, flags=re.S):
        members = []
        for stmt in sm.group(2).split(";"):
            stmt = " ".join(stmt.split())
            if not stmt or stmt.startswith("const "):
                continue
            mm = re.fullmatch(r"([\w.]+)\s+(\w+)\s*((?:\[\s*\w+\s*\]\s*)*)", stmt)
            if not mm:
                raise ValueError("cannot parse member '%s' of %s" % (stmt, sm.group(1)))
            mtype = mm.group(1).rsplit(".", 1)[-1]
            members.append(Member(mtype, mm.group(2), re.findall(r"\[\s*(\w+)\s*\]", mm.group(3))))
        out.append((sm.group(1), members))
    return out


def parse_limits(text):
    """limits.yaml's restricted YAML: 'type:' lines, then indented 'field: integer' lines."""
    limits, current = {}, None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        if not line.startswith((" ", "\t")):
            current = line.rstrip(":").strip()
            limits.setdefault(current, {})
        elif current is not None:
            field, _, value = line.strip().partition(":")
            limits[current][field.strip()] = int(value)
    return limits


def _glint_package():
    """The generated classes: importable as they are, else from the build trees of this checkout."""
    candidates = [os.environ.get("GLINT_PYTHON_TYPES", "")]
    candidates += [os.path.join(_SOURCE_ROOT, b, "lcmtypes", "python") for b in ("build", "build-py")]
    try:
        return importlib.import_module("glint")
    except ImportError:
        pass
    for path in candidates:
        if path and os.path.isfile(os.path.join(path, "glint", "__init__.py")):
            sys.path.insert(0, path)
            return importlib.import_module("glint")
    raise ImportError("no generated glint message classes: build the glint_lcmtypes_python target and put "
                      "build/lcmtypes/python on PYTHONPATH (or set GLINT_PYTHON_TYPES)")


def _definitions_dir(glint_pkg):
    for d in (os.path.join(os.path.dirname(glint_pkg.__file__), "definitions"),
              os.environ.get("GLINT_LCMTYPES_DIR", ""), os.path.join(_SOURCE_ROOT, "lcmtypes")):
        if d and os.path.isfile(os.path.join(d, "limits.yaml")):
            return d
    raise FileNotFoundError("no message definitions (glint/definitions/limits.yaml) beside the generated classes")


_cache = {}


def load():
    """(Layouts, {type name: generated class}), loaded once."""
    if "layouts" not in _cache:
        pkg = _glint_package()
        d = _definitions_dir(pkg)
        structs = {}
        for fname in sorted(os.listdir(d)):
            if fname.endswith(".lcm"):
                with open(os.path.join(d, fname), encoding="utf-8") as f:
                    for name, members in parse_lcm(f.read()):
                        structs[name] = Struct(name, members)
        with open(os.path.join(d, "limits.yaml"), encoding="utf-8") as f:
            limits = parse_limits(f.read())
        _cache["layouts"] = Layouts(structs, limits)
        _cache["classes"] = {name: getattr(pkg, name) for name in structs if hasattr(pkg, name)}
    return _cache["layouts"], _cache["classes"]
