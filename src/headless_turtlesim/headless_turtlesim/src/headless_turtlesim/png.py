"""Minimal PNG writer (8-bit RGB, zlib + struct), so snapshots need no imaging library."""
import os
import struct
import zlib

import numpy as np


def _chunk(kind, data):
    return (struct.pack('>I', len(data)) + kind + data
            + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff))


def encode(rgb):
    """PNG bytes of an (h, w, 3) uint8 array."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    rows = np.zeros((h, 1 + 3 * w), dtype=np.uint8)   # filter byte 0 (None) before every row
    rows[:, 1:] = rgb.reshape(h, 3 * w)
    return (b'\x89PNG\r\n\x1a\n'
            + _chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
            + _chunk(b'IDAT', zlib.compress(rows.tobytes(), 6))
            + _chunk(b'IEND', b''))


def write(path, rgb):
    """Write an (h, w, 3) uint8 array to path as PNG, atomically (a reader never sees half a file)."""
    tmp = '%s.tmp' % path
    with open(tmp, 'wb') as f:
        f.write(encode(rgb))
    os.replace(tmp, path)
