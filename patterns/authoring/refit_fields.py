"""Carry patterns drawn to the old egg outline over to the FaceKit face (authoring only).

Until the canvas came from a real head (``canvas_from_facekit.py``) the face was an egg,
widest at the crown; the colour fields that run to the face's edge (三块瓦, 六分脸, ...)
were drawn to it. This script moves each control point of the named SVG files radially
about the centre (500, 625): a point at angle θ and radius r, with ``u = r / r_old(θ)``,
goes to ``r · (1 + w(u) (r_new(θ) / r_old(θ) − 1))``, where ``r_old`` and ``r_new`` are the
radii of the egg and of the new painted face (``field/field/zheng_lian.svg``, the outline
without the ears) and ``w`` rises smoothly from 0 at ``u = U0`` to 1 at the edge. So an edge
that lay on the egg lies on the new face (no spill past the jaw, no bare strip at the
temples), and the inner parts of a field (the cut-outs around sockets and brows, which
patterns on top must still meet) stay where they were.

Run ``python patterns/authoring/refit_fields.py FILE.svg ...`` once per file: it rewrites
the path data in place (it is not idempotent: run it on the egg-era file only).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

from lianpu._core import flatten_cubics
from lianpu.bank.svgpath import parse_path

ROOT = Path(__file__).resolve().parents[1]
CENTRE = np.array([500.0, 625.0])
U0 = 0.7
#: The egg outline of canvas.toml before the FaceKit canvas (commit d553a39).
OLD_OUTLINE = (
    "M500,18 C552.3,18 606.1,23.5 655,42 C700.1,59.1 744.2,83.7 778,118 C813.2,153.7 "
    "835.4,201.4 854,248 C875.7,302.4 882.2,361.9 890,420 C899.1,487.8 900.9,556.6 900,625 "
    "C899.3,678.4 898.6,732.3 890,785 C882.2,832.6 870.9,879.9 854,925 C835.6,974.1 "
    "812.6,1022.4 782,1065 C753.3,1105 719.5,1142.5 680,1172 C649.4,1194.8 616.3,1216.2 "
    "580,1228 C554.2,1236.3 527.1,1242 500,1242 C472.9,1242 445.8,1236.3 420,1228 "
    "C383.7,1216.2 350.6,1194.8 320,1172 C280.5,1142.5 246.7,1105 218,1065 C187.4,1022.4 "
    "164.4,974.1 146,925 C129.1,879.9 117.8,832.6 110,785 C101.4,732.3 100.7,678.4 100,625 "
    "C99.1,556.6 100.9,487.8 110,420 C117.8,361.9 124.3,302.4 146,248 C164.6,201.4 "
    "186.8,153.7 222,118 C255.8,83.7 299.9,59.1 345,42 C393.9,23.5 447.7,18 500,18 Z")


def radius_of(d: str):
    """``r(θ)`` of a star-shaped closed path about CENTRE, as an interpolating function."""
    poly = flatten_cubics(np.ascontiguousarray(parse_path(d)[0]), 0.2)[0] - CENTRE
    th = np.arctan2(poly[:, 1], poly[:, 0])
    r = np.hypot(poly[:, 0], poly[:, 1])
    o = np.argsort(th)
    th, r = th[o], r[o]
    th = np.concatenate([th - 2 * np.pi, th, th + 2 * np.pi])
    r = np.concatenate([r, r, r])
    return lambda t: np.interp(t, th, r)


def warp(p: np.ndarray, r_old, r_new) -> np.ndarray:
    v = p - CENTRE
    th = np.arctan2(v[..., 1], v[..., 0])
    r = np.hypot(v[..., 0], v[..., 1])
    ro, rn = r_old(th), r_new(th)
    u = r / ro
    s = np.clip((u - U0) / (1 - U0), 0, 1)
    w = s * s * (3 - 2 * s)
    k = 1 + w * (rn / ro - 1)
    return CENTRE + v * k[..., None]


def fmt(subs) -> str:
    out = []
    for c in subs:
        q = lambda a: f"{a[0]:.1f},{a[1]:.1f}"  # noqa: E731
        out.append(f"M{q(c[0, 0])} " + " ".join(f"C{q(s[1])} {q(s[2])} {q(s[3])}" for s in c)
                   + " Z")
    return " ".join(out)


def main(files) -> int:
    face = re.search(r'<path d="([^"]*)"',
                     (ROOT / "field/field/zheng_lian.svg").read_text("utf-8")).group(1)
    r_old, r_new = radius_of(OLD_OUTLINE), radius_of(face)
    for f in files:
        path = Path(f)
        text = path.read_text("utf-8")
        text = re.sub(r'<path d="([^"]*)"',
                      lambda m: f'<path d="{fmt([warp(c, r_old, r_new) for c in parse_path(m.group(1))])}"',
                      text)
        path.write_text(text, "utf-8")
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
