"""The pre-decode check, as lcmtypes/check.hpp does it in C++: the encoding is walked without
decoding (the fingerprint, every fixed field, every count against zero, its maximum in
limits.yaml and the bytes present, every string against its maximum, the bytes present and its
terminating NUL) before the generated decode runs. A message the C++ side counts as a decode
error is one here too. Bytes after the encoding are allowed, as the decoders ignore them.
"""
from .layout import INTEGER_BYTES, PRIMITIVE_BYTES, STRING_MIN_BYTES


class CheckError(ValueError):
    """A message refused before decoding: str() names the field and what is wrong."""


class _Cursor:
    __slots__ = ("data", "pos", "end")

    def __init__(self, data):
        self.data, self.pos, self.end = data, 0, len(data)

    def left(self):
        return self.end - self.pos

    def fits(self, n, min_bytes, field):
        if min_bytes == 0 or n <= self.left() // min_bytes:
            return
        raise CheckError("%s: %d elements of at least %d bytes, but only %d bytes left"
                         % (field, n, min_bytes, self.left()))

    def skip(self, n, elem_bytes, field):
        self.fits(n, elem_bytes, field)
        self.pos += n * elem_bytes

    def integer(self, nbytes, field):
        if self.left() < nbytes:
            raise CheckError(field + ": truncated")
        v = int.from_bytes(self.data[self.pos:self.pos + nbytes], "big", signed=True)
        self.pos += nbytes
        return v

    def string(self, max_bytes, field):
        length = self.integer(4, field)
        if length < 1:
            raise CheckError("%s: string length %d (at least 1, the NUL)" % (field, length))
        if length > max_bytes:
            raise CheckError("%s: string of %d bytes exceeds the maximum %d" % (field, length, max_bytes))
        if length > self.left():
            raise CheckError("%s: string of %d bytes, but only %d left" % (field, length, self.left()))
        if self.data[self.pos + length - 1] != 0:
            raise CheckError(field + ": string without its terminating NUL")
        self.pos += length


def _walk(layouts, struct, r):
    counts = {}
    for m in struct.members:
        field = struct.name + "." + m.name
        if m.is_count:
            v = r.integer(INTEGER_BYTES[m.type], field)
            if v < 0:
                raise CheckError("%s: negative count %d" % (field, v))
            if v > struct.limits[m.name]:
                raise CheckError("%s: count %d exceeds the maximum %d" % (field, v, struct.limits[m.name]))
            counts[m.name] = v
            continue
        n = 1
        for d in m.dims:
            n *= int(d) if d.isdigit() else counts[d]
        if m.type in PRIMITIVE_BYTES:
            r.skip(n, PRIMITIVE_BYTES[m.type], field)
        elif m.type == "string":
            r.fits(n, STRING_MIN_BYTES, field)
            for _ in range(n):
                r.string(struct.limits[m.name], field)
        else:
            sub = layouts.structs[m.type]
            if sub.fixed_bytes is not None:
                r.skip(n, sub.min_bytes, field)
            else:
                r.fits(n, sub.min_bytes, field)
                for _ in range(n):
                    _walk(layouts, sub, r)


def check_encoded(layouts, struct, fingerprint, data):
    """Raises CheckError when data does not start with a well-formed message of this type."""
    if len(data) < 8:
        raise CheckError("fingerprint: truncated")
    if data[:8] != fingerprint:
        raise CheckError("fingerprint: not a " + struct.name)
    if struct.fixed_bytes is not None:  # the common case, without the walk
        if len(data) - 8 < struct.fixed_bytes:
            raise CheckError(struct.name + ": truncated")
        return
    r = _Cursor(data)
    r.pos = 8
    _walk(layouts, struct, r)
