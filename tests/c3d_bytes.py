"""Byte offsets inside a C3D file's parameter section, for tests that corrupt one byte."""
from __future__ import annotations

import struct


def param_offsets(src: bytes) -> dict:
    """``(GROUP, NAME) -> (offset of the record's type byte, type, dims, offset of its data)``."""
    pstart = (src[0] - 1) * 512
    pb = src[pstart: pstart + src[pstart + 2] * 512]
    groups, where = {}, {}
    pos = 4
    while pos < len(pb):
        nch, gid = struct.unpack("bb", pb[pos: pos + 2])
        if nch == 0:
            break
        name = pb[pos + 2: pos + 2 + abs(nch)].decode("latin-1")
        op = pos + 2 + abs(nch)
        off = struct.unpack("<h", pb[op: op + 2])[0]
        if gid < 0:
            groups[-gid] = name
        else:
            typ = struct.unpack("b", pb[op + 2: op + 3])[0]
            nd = pb[op + 3]
            where[(gid, name)] = (pstart + op + 2, typ, list(pb[op + 4: op + 4 + nd]), pstart + op + 4 + nd)
        if off == 0:
            break
        pos = op + off
    return {(groups.get(g, "?"), n): v for (g, n), v in where.items()}
