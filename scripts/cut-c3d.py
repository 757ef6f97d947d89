#!/usr/bin/env python3
"""Keeps the first N frames of an Intel float C3D file (header last-frame word patched, the
data section cut after N whole frames). Used once to make tests/data/c3d/cmu_01_01_first5s.c3d
from the CMU Graphics Lab capture 01_01.c3d; the kept bytes are the original's."""
import struct, sys

src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
b = bytearray(open(src, "rb").read())
points, analog, first, last = struct.unpack("<4H", b[2:10])
scale = struct.unpack("<f", b[12:16])[0]
data_block = struct.unpack("<H", b[16:18])[0]
assert scale < 0, "float files only"
per_frame = (4 * points + analog) * 4
start = (data_block - 1) * 512
b[8:10] = struct.pack("<H", first + n - 1)
out = b[: start + n * per_frame]
out += b"\0" * (-len(out) % 512)
open(dst, "wb").write(out)
