#!/usr/bin/env python3
"""Golden serialization codes for tests/learn/test_serialization.cpp.

Point Transformer V3 (Pointcept, pointcept/models/utils/serialization) orders voxels by Z-order and
Hilbert codes of their integer grid coordinates. This script is an independent, deliberately slow
restatement of the published algorithms on lists of bits (no Pointcept code, pure Python), written
from their definitions:

- Z-order (Morton, as OCNN and Pointcept lay it out): bit i of x, y, z goes to bit 3i+2, 3i+1, 3i
  of the code (x most significant within each triple).
- Hilbert (J. Skilling, "Programming the Hilbert curve", AIP Conf. Proc. 707, 2004, in the form of
  the bit-array port Pointcept uses): the "inverse undo" sweep over the bits of the axes from the
  most significant, then the axes' bits interleaved (bit-major, x first) and Gray-decoded over the
  whole 3*depth-bit string (prefix XOR), read most significant bit first.
- "trans" orders swap x and y before encoding; the batch index goes above the 3*depth code bits.

Checked once against the reference itself: Pointcept's own serialization functions
(pointcept/models/utils/serialization, commit d74c646), run under Debian's python3-torch on the
committed coordinates, give all 448 codes of serialization.txt (z, z-trans, hilbert, hilbert-trans).

Run once (`python3 tests/goldens/serialization.py > tests/goldens/serialization.txt`); the test
reads the committed numbers, this script is not run at test time. Output lines:
`order depth batch x y z code`.
"""
import random


def bits_msb_first(v, depth):
    return [(v >> (depth - 1 - i)) & 1 for i in range(depth)]


def z_order(x, y, z, depth):
    code = 0
    for i in range(depth):
        code |= ((x >> i) & 1) << (3 * i + 2)
        code |= ((y >> i) & 1) << (3 * i + 1)
        code |= ((z >> i) & 1) << (3 * i)
    return code


def hilbert(x, y, z, depth):
    g = [bits_msb_first(c, depth) for c in (x, y, z)]  # g[dim][bit], bit 0 = most significant
    for bit in range(depth):
        for dim in range(3):
            if g[dim][bit]:
                for j in range(bit + 1, depth):  # invert the lower bits of axis 0
                    g[0][j] ^= 1
            else:
                for j in range(bit + 1, depth):  # exchange the lower bits of axis 0 and this axis
                    if g[0][j] != g[dim][j]:
                        g[0][j] ^= 1
                        g[dim][j] ^= 1
    flat = [g[dim][bit] for bit in range(depth) for dim in range(3)]
    acc, code = 0, 0
    for b in flat:  # Gray decode: each output bit is the XOR of this and every earlier input bit
        acc ^= b
        code = (code << 1) | acc
    return code


def encode(order, depth, batch, x, y, z):
    if order.endswith("-trans"):
        x, y = y, x
    base = z_order if order.startswith("z") else hilbert
    return (batch << (3 * depth)) | base(x, y, z, depth)


def main():
    rng = random.Random(20240616)
    for depth in (1, 2, 3, 5, 8, 11, 16):
        pts = [(0, 0, 0), ((1 << depth) - 1,) * 3, (1 << (depth - 1), 0, 0), (0, 1 << (depth - 1), 0)]
        pts += [tuple(rng.randrange(1 << depth) for _ in range(3)) for _ in range(12)]
        for k, (x, y, z) in enumerate(pts):
            batch = k % 3
            for order in ("z", "z-trans", "hilbert", "hilbert-trans"):
                print(order, depth, batch, x, y, z, encode(order, depth, batch, x, y, z))


if __name__ == "__main__":
    main()
