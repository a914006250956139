"""Checks headless-Chromium screenshots of the web page: not blank, both curves drawn
(blue p(H), orange p_X1), and different slider values give different pictures.
A minimal PNG reader (8-bit RGB/RGBA, all five filters), standard library only.
Usage: python3 check_png.py SHOT_A.png SHOT_B.png
"""
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), "8-bit RGB or RGBA expected"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    channels = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


def census(path):
    width, height, ch, rows = read_png(path)
    blue = orange = ink = 0
    for row in rows:
        for x in range(width):
            r, g, b = row[x * ch], row[x * ch + 1], row[x * ch + 2]
            ink += r < 200 or g < 200 or b < 200
            blue += b > 140 and r < 60 and g < 150
            orange += r > 180 and 60 < g < 140 and b < 60
    return width * height, ink, blue, orange, b"".join(rows)


ok = True
pixels = []
for path in sys.argv[1:3]:
    total, ink, blue, orange, raw = census(path)
    print(f"{path}: {ink} of {total} pixels drawn, {blue} blue (p(H)), {orange} orange (p_X1)")
    ok &= ink > total // 200 and blue > 300 and orange > 300
    pixels.append(raw)
if pixels[0] == pixels[1]:
    print("the two slider settings gave identical pictures")
    ok = False
sys.exit(0 if ok else 1)
