"""glint_log: glint's LCM logs in pure Python (the standard library; pandas for to_dataframes).

    from glint_log import read_log, to_dataframes
    log = read_log("runs/x/swarm.lcmlog")
    log.corrupt_records, log.truncated_tail_bytes, log.decode_errors
    for rec in log["REL_POSE_1"]: rec.msg.poses[0].position_m
    frames = to_dataframes(log)          # {channel: DataFrame}

The reader makes the checks of the C++ one (runtime/log_file.cpp, lcmtypes/check.hpp); see
reader.py and docs/python.md. The message classes are lcm-gen's (package glint, built into
build/lcmtypes/python, installed into share/glint/python).
"""
from .frames import message_rows, to_dataframes, to_dict
from .reader import (CHANNEL_TYPES, Log, LogFile, Record, decode_message, parse_trailer, read_log,
                     type_of_channel)

__all__ = ["read_log", "to_dataframes", "to_dict", "message_rows", "Log", "LogFile", "Record",
           "decode_message", "parse_trailer", "type_of_channel", "CHANNEL_TYPES"]
