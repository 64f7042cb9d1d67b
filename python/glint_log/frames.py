"""Logs as pandas tables: one DataFrame per channel.

Columns: log_event and log_timestamp_us (the record's), then the message's fields. A fixed array
becomes one column per element (vel_mps -> vel_mps_0, vel_mps_1, vel_mps_2; covariance[16] ->
covariance_0..15), a nested struct its fields with a "name." prefix. A type with exactly one
variable count (relative_poses_t.num_poses, truth_t.num_agents, formation_t.num_agents,
blob_observation_t.num_blobs) gives one row per element: the arrays sized by that count side by
side, the message's other fields repeated on every row (prefixed "msg_" where an element has a
field of the same name: msg_utime, msg_sender_id of relative_poses_t), so a message with no
elements has no row. Byte arrays (image_t.data) stay one bytes cell; the variable arrays of a type
with several counts (agent_state_t) stay list cells. Undecodable records have no row.
"""
from . import layout


def _flatten_value(layouts, mtype, dims, value, name, out):
    if dims:
        if mtype == "byte" and len(dims) == 1:
            out[name] = bytes(value)
            return
        if not dims[0].isdigit():  # variable: a list cell
            out[name] = _plain(layouts, mtype, dims, value)
            return
        for k, v in enumerate(value):
            _flatten_value(layouts, mtype, dims[1:], v, "%s_%d" % (name, k), out)
        return
    if mtype in layouts.structs:
        for m in layouts.structs[mtype].members:
            _flatten_value(layouts, m.type, m.dims, getattr(value, m.name), name + "." + m.name, out)
        return
    out[name] = value


def _plain(layouts, mtype, dims, value):
    """A field as plain lists and dicts."""
    if dims:
        if mtype == "byte" and len(dims) == 1:
            return bytes(value)
        return [_plain(layouts, mtype, dims[1:], v) for v in value]
    if mtype in layouts.structs:
        return to_dict(value, mtype)
    return value


def to_dict(msg, type_name):
    """A decoded message as a dict of plain values (nested structs as dicts, arrays as lists)."""
    layouts, _ = layout.load()
    return {m.name: _plain(layouts, m.type, m.dims, getattr(msg, m.name)) for m in layouts.structs[type_name].members}


def _explode_count(struct):
    """The one count whose arrays make rows, or None."""
    counts = [m.name for m in struct.members if m.is_count]
    if len(counts) != 1:
        return None
    users = [m for m in struct.members if m.dims and m.dims[0] == counts[0]]
    if all(m.type == "byte" for m in users):
        return None
    return counts[0]


def message_rows(msg, type_name):
    """The rows (dicts) of one message, as described at the top of this module."""
    layouts, _ = layout.load()
    struct = layouts.structs[type_name]
    count = _explode_count(struct)
    base = {}
    for m in struct.members:
        if count is None or not (m.dims and m.dims[0] == count):
            _flatten_value(layouts, m.type, m.dims, getattr(msg, m.name), m.name, base)
    if count is None:
        return [base]
    rows = []
    for k in range(getattr(msg, count)):
        row = {}
        for m in struct.members:
            if m.dims and m.dims[0] == count:
                elem = getattr(msg, m.name)[k]
                if m.type in layouts.structs and len(m.dims) == 1:
                    for sm in layouts.structs[m.type].members:
                        _flatten_value(layouts, sm.type, sm.dims, getattr(elem, sm.name), sm.name, row)
                else:
                    _flatten_value(layouts, m.type, m.dims[1:], elem, m.name, row)
        merged = {("msg_" + key if key in row else key): v for key, v in base.items()}
        merged.update(row)
        rows.append(merged)
    return rows


def to_dataframes(log, channels=None):
    """{channel: pandas.DataFrame} of the decoded records (all channels, or those named)."""
    import pandas as pd  # only here: the reader itself needs no pandas

    out = {}
    for channel, records in log.channels.items():
        if channels is not None and channel not in channels:
            continue
        rows = []
        for rec in records:
            if rec.msg is None:
                continue
            for row in message_rows(rec.msg, rec.type_name):
                full = {"log_event": rec.event_number, "log_timestamp_us": rec.timestamp_us}
                full.update(row)
                rows.append(full)
        if rows or any(r.type_name for r in records):
            out[channel] = pd.DataFrame(rows)
    return out
