#!/usr/bin/env python3
# Writes the hand-made fuzz_raster inputs that need exact values (regressions/raster/: model matrices at the int32
# limits; corpus/raster/: the textured pipeline's seeds): each value encoded as fixel::fuzz::Bytes (fuzz_common.h)
# reads it, in the order in which fuzz_raster.h's raster_pipeline() reads them. Run it again after changing that order:
#   python3 tests/fuzz/raster_inputs.py
import os
import struct

ONE = 1 << 16  # 1.0 in Q15.16
INT32_MIN, INT32_MAX = -(1 << 31), (1 << 31) - 1
OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'regressions', 'raster')
CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'corpus', 'raster')


class Writer:
    """The inverse of fixel::fuzz::Bytes: each method writes what the reader's method of that name reads back."""

    def __init__(self):
        self.data = bytearray()

    def u8(self, v):
        self.data += struct.pack('<B', v)

    def u16(self, v):
        self.data += struct.pack('<H', v & 0xFFFF)

    def u32(self, v):
        self.data += struct.pack('<I', v & 0xFFFFFFFF)

    def flag(self, v):
        self.u8(1 if v else 0)

    def range(self, lo, hi, v):
        assert lo <= v <= hi, (lo, hi, v)
        span, raw = hi - lo + 1, v - lo
        if span <= 0x100:
            self.u8(raw)
        elif span <= 0x10000:
            self.u16(raw)
        else:
            self.u32(raw)

    def size(self, largest, v):
        bits = 0
        while (1 << (bits + 1)) <= largest:
            bits += 1
        k = 0
        while (1 << k) < v:
            k += 1
        self.range(0, bits, k)
        self.range(1, min(largest, 1 << k), v)

    def small(self, units, v):
        self.range(-units * ONE, units * ONE, v)

    def colour(self, rgb):
        for c in rgb:
            self.range(0, 1 << 30, c)


def pipeline(model_rows, texture=None):
    """One draw of a lit triangle, through the given model matrix (rows 0..2), seen by a camera at (0, 0, 1) looking
    down -Z, so that the model-view's upper 3×3 is the model's exactly. With `texture` (width and height bits, level
    count, format, the draw's texturing bits of render_check.h's texturing_of), the triangle has texture coordinates
    (0, 0), (2, 0), (0, 2) and is drawn with that texture, its texels a pattern."""
    w = Writer()
    w.u8(1)  # pipeline
    w.u8(4)  # wild: raw model matrices only
    w.size(512, 32)
    w.size(512, 24)
    w.range(1, 24, 7)  # band height
    w.range(0, 6, 0)  # rgb565
    w.range(0, 7, 0)  # no stride padding
    w.flag(False)  # all the scratch memory needed
    for v in (0, 0, 0):
        w.small(2, v)  # eye = this + (0, 0, z)
    w.range(ONE, 16 * ONE, ONE)  # z = 1
    for v in (0, 0, 0):
        w.small(1, v)  # target
    for v in (0, 0, 0):
        w.small(1, v)  # up = (0, 1, 0) + this
    w.range(0x02000000, 0x60000000, 0x2AAAAAAB)  # fovy 60 degrees
    w.range(1 << 10, 1 << 17, ONE)  # near 1
    w.range(2, 1024, 10)  # far = 10 near
    w.colour((0, 0, 0))  # background
    w.flag(False)  # no dither
    w.range(0, 4, 1)  # one light
    for _ in range(4):
        w.range(0, 1, 0)  # directional
        for v in (ONE, ONE, ONE):
            w.small(16, v)
        w.colour((1 << 28,) * 3)
        w.colour((1 << 29,) * 3)
        w.colour((0, 0, 0))
    w.range(1, 3, 1)  # one draw
    for row in model_rows:
        for v in row:
            w.u32(v)
    w.colour((1 << 30,) * 3)
    w.colour((1 << 30,) * 3)
    w.colour((0, 0, 0))
    w.range(0, 1024, 16)  # shininess
    w.range(0, 2, 1)  # Gouraud
    w.range(0, 2, 2)  # no culling
    w.range(1, 48, 3)  # vertices
    w.range(1, 48, 1)  # triangles
    w.flag(False)  # no colours
    w.flag(False)  # 16-bit indices
    w.range(-15, -12, -14)  # position exponent
    for v in (0, 0, 0):
        w.range(-(1 << 17), 1 << 17, v)  # centre
    for v in (0, 0, 0, 16384, 0, 0, 0, 16384, 0):
        w.u16(v)  # positions
    for v in (0, 0, 16384) * 3:
        w.u16(v)  # normals
    for v in (0, 1, 2):
        w.u16(v)  # indices
    if texture is None:
        return bytes(w.data)  # no texture coordinates
    wb, hb, levels, texel_format, bits = texture
    w.flag(True)  # texture coordinates
    for v in (0, 0, 2 * ONE, 0, 0, 2 * ONE):
        w.range(-8 * ONE, 8 * ONE, v)
    w.range(0, 11, wb)
    w.range(0, 11 - wb, hb)
    w.range(1, max(wb, hb) + 1, levels)
    w.range(0, 1, texel_format)
    texel_bytes = 2 if texel_format == 0 else 3
    for level in range(levels):
        for i in range((1 << (max(wb - level, 0) + max(hb - level, 0))) * texel_bytes):
            w.u8((37 * i + 91 * level) & 0xFF)
    w.u8(bits | 8)  # this draw textured
    return bytes(w.data)


def write(name, data, folder=OUT):
    with open(os.path.join(folder, name), 'wb') as f:
        f.write(data)


# normal_matrix: cofactors within 2^32 of 2^63, where round_shift's added half overflows int64.
write('normal-matrix-cofactor-rounding-overflow',
      pipeline([(ONE, 0, 0, 0), (0, INT32_MIN, INT32_MIN, 0), (0, INT32_MAX, INT32_MIN, -3 * ONE)]))
# normal_matrix: the determinant of a model of scale 4096 (beyond about 1300 it left int64; fixed in 7dd3658).
write('normal-matrix-determinant-overflow',
      pipeline([(4096 * ONE, 0, 0, 0), (0, 4096 * ONE, 0, 0), (0, 0, 4096 * ONE, -3 * ONE)]))
# Seeds of the textured pipeline: a 4 × 4 rgb565 texture with its 3 levels, bilinear with mipmaps; 8 × 2 rgb888 of
# one level, nearest and clamped.
IDENTITY_BACK = [(ONE, 0, 0, 0), (0, ONE, 0, 0), (0, 0, ONE, -3 * ONE)]
write('pipeline-textured-bilinear-mipmaps', pipeline(IDENTITY_BACK, (2, 2, 3, 0, 1 | 4)), CORPUS)
write('pipeline-textured-nearest-clamp', pipeline(IDENTITY_BACK, (3, 1, 1, 1, 2)), CORPUS)
