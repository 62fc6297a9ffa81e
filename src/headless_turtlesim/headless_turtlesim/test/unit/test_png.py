"""Unit tests of the PNG writer: a valid file that decodes to the same pixels."""
import struct
import zlib

import numpy as np

from headless_turtlesim import png


def test_png_roundtrip(tmp_path):
    img = np.zeros((500, 500, 3), dtype=np.uint8)
    img[10, 20] = (1, 2, 3)
    img[:, 499] = (255, 0, 128)
    path = tmp_path / 'a.png'
    png.write(str(path), img)
    data = path.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    w, h, depth, ctype = struct.unpack('>IIBB', data[16:26])
    assert (w, h, depth, ctype) == (500, 500, 8, 2)
    pos, idat = 8, b''
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        crc, = struct.unpack('>I', data[pos + 8 + n:pos + 12 + n])
        assert crc == zlib.crc32(kind + body) & 0xffffffff
        if kind == b'IDAT':
            idat += body
        pos += 12 + n
    rows = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(500, 1 + 1500)
    assert (rows[:, 0] == 0).all()
    assert (rows[:, 1:].reshape(500, 500, 3) == img).all()
    from PIL import Image   # python3-pil: a declared test dependency, installed by install-deps
    with Image.open(str(path)) as im:
        assert im.size == (500, 500) and im.getpixel((20, 10)) == (1, 2, 3)
