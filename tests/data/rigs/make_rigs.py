#!/usr/bin/env python3
"""Writes the small defect files of tests/data/rigs (run again after editing; the outputs are committed).

keys_past_end.b3d: a two-bone bar whose clip declares 10 frames while its keys run to frame 12, as the
Minetest players do (Assimp's validation refuses it: "mPositionKeys[..].mTime is larger than mDuration").
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def chunk(tag, body):
    return tag.encode() + struct.pack("<i", len(body)) + body


def node(name, t, body):
    head = name.encode() + b"\0" + struct.pack("<3f", *t) + struct.pack("<3f", 1, 1, 1) + struct.pack("<4f", 1, 0, 0, 0)
    return chunk("NODE", head + body)


def bar_mesh():
    """A square bar from y=0 to y=2: rings of 4 vertices at y = 0, 1, 2."""
    verts = []
    for y in (0.0, 1.0, 2.0):
        for x, z in ((-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2)):
            verts.append((x, y, z))
    tris = []
    for ring in range(2):
        for k in range(4):
            a, b = ring * 4 + k, ring * 4 + (k + 1) % 4
            c, d = a + 4, b + 4
            tris += [(a, c, b), (b, c, d)]
    tris += [(0, 1, 2), (0, 2, 3), (8, 10, 9), (8, 11, 10)]
    vrts = struct.pack("<3i", 0, 0, 0) + b"".join(struct.pack("<3f", *v) for v in verts)
    body = struct.pack("<i", -1) + chunk("VRTS", vrts) + chunk("TRIS", struct.pack("<i", -1) + b"".join(struct.pack("<3i", *t) for t in tris))
    return chunk("MESH", body)


def keys(rest, last_frame, bend):
    body = struct.pack("<i", 1 | 4)
    for f in range(0, last_frame + 1, 2):
        a = bend * f / last_frame
        body += struct.pack("<i", f) + struct.pack("<3f", *rest) + struct.pack("<4f", math.cos(a / 2), 0, 0, math.sin(a / 2))
    return chunk("KEYS", body)


def bone(pairs):
    return chunk("BONE", b"".join(struct.pack("<if", v, w) for v, w in pairs))


def keys_past_end():
    lower = [(v, 1.0) for v in range(0, 4)] + [(v, 0.5) for v in range(4, 8)]
    upper = [(v, 0.5) for v in range(4, 8)] + [(v, 1.0) for v in range(8, 12)]
    upper_node = node("upper", (0, 1, 0), bone(upper) + keys((0, 1, 0), 12, 0.6))
    lower_node = node("lower", (0, 0, 0), bone(lower) + keys((0, 0, 0), 12, 0.3) + upper_node)
    anim = chunk("ANIM", struct.pack("<iif", 0, 10, 10.0))
    root = node("bar", (0, 0, 0), bar_mesh() + anim + lower_node)
    return chunk("BB3D", struct.pack("<i", 1) + root)


if __name__ == "__main__":
    with open(os.path.join(HERE, "keys_past_end.b3d"), "wb") as f:
        f.write(keys_past_end())
