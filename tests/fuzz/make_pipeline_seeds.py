#!/usr/bin/env python3
"""Writes the pipeline fuzzer's seeds (corpus/pipeline/) in the input format pipeline_fuzz.cc
describes: small clips in which the tool is tracked, the target found and contact classified,
both chroma layouts with padded strides, odd sizes, the largest size, and sizes Init refuses.
Deterministic: running it again gives the same bytes."""
import os
import random
import struct
import sys

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "pipeline")

NV12, LEFT, FREE, REACH, MIRROR, RESET = 1, 2, 4, 8, 16, 32


def header(width, height, luma_pad=0, chroma_pad=0, flags=0, h=13, k=3, n=3, frames=8,
           interval_ms=33, rotation=0, block=40, merge_gap_px=24, history=5):
    flags |= (rotation // 90) << 6
    return struct.pack("<HHBBBBBBBBBBB", width, height, luma_pad, chroma_pad, flags, h,
                       (k - 1) // 2, n - 1, frames - 1, interval_ms,
                       nearest(block, lambda b: 8 + b * 312 // 255),
                       nearest(merge_gap_px, lambda b: b * 200 // 255), history - 1)


def nearest(value, decode):
    """The header byte whose decoded value (as pipeline_fuzz.cc decodes it) is nearest `value`."""
    return min(range(256), key=lambda b: abs(decode(b) - value))


def clip(width, height, frames, flags=0, tool=True, target=None, seed=1):
    """Visible pixels of `frames` frames: a moving noise background, a still grey tool from the
    hand's corner towards the centre, and a red target square moving by target's (dx, dy) per
    frame. target = (x, y, size, dx, dy) in luma pixels."""
    rng = random.Random(seed)
    left = flags & LEFT
    cw, ch = (width + 1) // 2, (height + 1) // 2
    out = bytearray()
    for f in range(frames):
        luma = [[rng.randrange(256) for _ in range(width)] for _ in range(height)]
        u = [[128] * cw for _ in range(ch)]
        v = [[128] * cw for _ in range(ch)]
        if tool:  # a bar 5 px wide from the bottom corner halfway up the frame
            for y in range(height // 2, height):
                t = (y - height // 2) / max(1, height // 2)
                x0 = int(width * (0.5 + 0.45 * t)) if not left else int(width * (0.5 - 0.45 * t))
                for x in range(max(0, x0 - 2), min(width, x0 + 3)):
                    luma[y][x] = 200
        if target:
            tx, ty, size, dx, dy = target
            tx, ty = tx + dx * f, ty + dy * f
            for y in range(max(0, ty), min(height, ty + size)):
                for x in range(max(0, tx), min(width, tx + size)):
                    luma[y][x] = 76
                    u[y // 2][x // 2], v[y // 2][x // 2] = 85, 255
        for row in luma:
            out += bytes(row)
        if flags & NV12:
            for j in range(ch):
                out += bytes(b for i in range(cw) for b in (u[j][i], v[j][i]))
        else:
            for plane in (u, v):
                for row in plane:
                    out += bytes(row)
    return bytes(out)


def seeds():
    yield "track_i420", header(48, 32, frames=7) + clip(48, 32, 7, target=(6, 4, 6, 1, 0))
    yield "track_nv12_padded_left", (
        header(48, 32, luma_pad=13, chroma_pad=7, flags=NV12 | LEFT, frames=7) +
        clip(48, 32, 7, flags=NV12 | LEFT, target=(30, 6, 6, -1, 1), seed=2))
    # A big target next to the aim point (reach mode) that jumps sideways: contact, a verdict.
    yield "contact_reach", (
        header(48, 32, flags=REACH, n=2, frames=8, interval_ms=33) +
        clip(48, 32, 8, flags=REACH, tool=False, target=(16, 10, 12, 2, 0), seed=3))
    yield "odd_size_rotated_reset", (
        header(33, 25, luma_pad=1, chroma_pad=1, flags=MIRROR | RESET | FREE, n=2, k=1, frames=6,
               rotation=270, block=13, merge_gap_px=200, history=15) +
        clip(33, 25, 6, target=(2, 2, 5, 1, 1), seed=4))
    yield "one_pixel", header(1, 1, n=1, k=1, frames=3, block=8, merge_gap_px=0, history=1) + bytes(
        [17, 90, 250])
    yield "largest_short_data", header(1280, 720, n=2, k=11, frames=3) + bytes(range(256)) * 4
    yield "vga_defaults_tiled", header(640, 480, n=1, h=13, k=11, frames=3) + bytes(
        random.Random(5).randrange(256) for _ in range(4099))
    yield "rejected_zero", header(0, 48) + b"\x80"
    yield "rejected_wide", header(1281, 720) + b"\x80"
    yield "rejected_tall", header(64, 721) + b"\x80"


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in seeds():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
        print(f"{name}: {len(data)} bytes")


if __name__ == "__main__":
    sys.exit(main())
