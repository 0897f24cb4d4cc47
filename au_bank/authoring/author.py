"""Author the actions of the AU bank: muscle pulls on the face, fitted to each class lattice.

The pulls of the AUs the ICT FaceKit does not measure are used by ``fit_facekit.py fit``,
which fits them on the current lattices; the others are fitted to the measured face there.
Run alone (from the repository root) it rewrites every file of ``au_bank/actions/`` from the
pulls, the bank as it was before the fit:

    .venv/bin/python au_bank/authoring/author.py --pulls-only

Each AU is a displacement field on the face canvas, a sum of a few *pulls* placed where
its muscle acts (a smooth compact bump around a centre, moving points by a vector, or
squashing them towards a line), optionally gated above or below the lip line or the eye
line. Every class the AU moves gets the lattice displacements that reproduce this field
best over its box (least squares over a grid and the points of every bank pattern of the
class), so that all classes move together: a brow and the white ground under it, a mouth
corner and the mouth interior. The written files are the source of truth; this script is
how they were first made (see README.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import lianpu  # noqa: E402
from lianpu.au.aubank import mirror_displacement  # noqa: E402
from lianpu.au.lattices import load_lattices  # noqa: E402

MID = 500.0
LIP = (998.0, 1012.0)  # the lip line band (upper lip above, lower lip below)
EYE = (610.0, 640.0)  # the eye line band (upper lid above)
SMOOTH = 0.1  # weight of the thin-plate term of the fit (relative to the data term)


def smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def gate(y, kind):
    if kind is None:
        return np.ones_like(y)
    band = {"upper": LIP, "lower": LIP, "above_eye": EYE, "below_eye": EYE}[kind]
    g = smoothstep((y - band[0]) / (band[1] - band[0]))  # 0 above the band, 1 below
    return g if kind in ("lower", "below_eye") else 1.0 - g


def bump(p, c, r):
    q = ((p[:, 0] - c[0]) / r[0]) ** 2 + ((p[:, 1] - c[1]) / r[1]) ** 2
    return np.where(q < 1.0, (1.0 - np.minimum(q, 1.0)) ** 2, 0.0)


def pull(c, r, v, g=None):
    """Move points near ``c`` (radii ``r``) by ``v``, with a smooth falloff."""
    def f(p):
        w = bump(p, c, r) * gate(p[:, 1], g)
        return w[:, None] * np.asarray(v, float)[None, :]
    f.centre = c
    f.kind = ("pull", c, r, v, g)
    return f


def squash(c, r, line, k, g=None, axis=1):
    """Move points near ``c`` a fraction ``k`` of the way to the line ``y = line``.

    With ``axis = 0`` the line is ``x = line``: squashing towards the midline moves points
    near it less and less, so a brow drawn together cannot cross it.
    """
    def f(p):
        w = bump(p, c, r) * gate(p[:, 1], g)
        out = np.zeros_like(p)
        out[:, axis] = w * k * (line - p[:, axis])
        return out
    f.centre = c
    f.kind = ("squash", c, r, line, k, g, axis)
    return f


def mirrored(f):
    def g(p):
        q = p.copy()
        q[:, 0] = 2 * MID - q[:, 0]
        out = f(q)
        out[:, 0] = -out[:, 0]
        return out
    return g


# -- the AUs: (pulls on the subject's right, classes moved); C AUs are mirrored --------
BROW_CLASSES = ["brow_ground", "eye_ground", "brow", "socket"]
MOUTH = ["mouth_corner", "cheek", "interior", "teeth"]
R_AUS = {
    "AU1R": ([pull((470, 540), (200, 200), (0, -95)),
              squash((470, 540), (200, 200), MID, 0.15, axis=0)], BROW_CLASSES + ["forehead"]),
    "AU2R": ([pull((185, 420), (240, 210), (0, -100)),
              pull((100, 420), (120, 220), (38, 0))],  # inwards along the face edge
             BROW_CLASSES),
    "AU4R": ([pull((465, 555), (190, 175), (0, 62)),
              squash((465, 555), (190, 175), MID, 0.4, axis=0),  # drawn together
              pull((320, 470), (170, 120), (3, 24)), pull((500, 565), (45, 110), (0, 16))],
             BROW_CLASSES + ["forehead", "nose_ground"]),
    "AU5R": ([pull((356, 600), (125, 90), (0, -22), "above_eye"),
              pull((356, 560), (190, 90), (0, -12))],
             ["eye_ground", "socket", "eyeball", "lid"]),
    "AU6R": ([pull((300, 780), (200, 150), (0, -40)),
              pull((356, 652), (130, 45), (0, -20), "below_eye")],
             ["eye_ground", "socket", "cheek", "eyeball"]),
    "AU7R": ([squash((356, 625), (135, 80), 612, 0.45)],
             ["eye_ground", "socket", "eyeball", "lid"]),
    "AU9R": ([pull((430, 830), (110, 130), (0, -18)), pull((470, 700), (80, 110), (4, -8)),
              pull((455, 560), (120, 90), (6, 14)), pull((430, 960), (110, 60), (0, -8), "upper")],
             ["nose_ground", "brow", "socket", "forehead", "nose", "mouth_corner", "cheek"]),
    "AU10R": ([pull((440, 975), (120, 75), (0, -26), "upper"),
               pull((420, 865), (90, 80), (-3, -12))],
              ["nose_ground", "nose", "mouth_corner", "cheek", "interior", "teeth"]),
    "AU11R": ([pull((405, 905), (90, 100), (-5, -10))], ["nose", "mouth_corner", "cheek"]),
    "AU12R": ([pull((392, 1000), (130, 105), (-45, -65)), pull((300, 840), (160, 150), (-6, -28)),
               pull((330, 745), (160, 60), (0, -12))],
              ["eye_ground", "socket"] + MOUTH),
    "AU13R": ([pull((392, 995), (80, 90), (-6, -26)), pull((360, 930), (90, 60), (0, -8))],
              MOUTH),
    "AU14R": ([pull((390, 1000), (70, 60), (-12, -3)),
               squash((410, 1002), (70, 40), 1002, 0.35)], MOUTH),
    "AU15R": ([pull((392, 1004), (120, 110), (-8, 65))], MOUTH),
    "AU16R": ([pull((450, 1025), (100, 80), (-3, 14), "lower")],
              ["mouth_corner", "cheek", "interior"]),
    "AU20R": ([pull((392, 1002), (130, 90), (-40, 5)),
               squash((430, 1002), (120, 40), 1002, 0.3)], MOUTH),
    # companions
    "AU41R": ([pull((356, 600), (130, 80), (0, 9), "above_eye")], ["eyeball", "lid"]),
    "AU45R": ([squash((356, 620), (200, 400), 646, 0.9)], ["eyeball", "pupil", "lid"]),
}
LIPS = ["mouth_corner", "interior", "teeth"]
JAW = ["mouth_corner", "cheek", "interior", "teeth", "field"]
C_AUS = {
    "AU17": ([pull((500, 1070), (220, 90), (0, -10), "lower"), pull((392, 1002), (60, 60), (0, -3))],
             ["mouth_corner", "interior", "field"]),
    "AU18": ([pull((395, 1000), (100, 70), (22, 0)), pull((500, 1012), (80, 30), (0, 3), "lower"),
              pull((500, 990), (80, 30), (0, -3), "upper")], LIPS),
    "AU22": ([pull((395, 1000), (100, 70), (16, 0)), pull((500, 985), (110, 50), (0, -9), "upper"),
              pull((500, 1020), (110, 50), (0, 10), "lower")], LIPS),
    "AU23": ([squash((500, 1002), (170, 40), 1002, 0.6), pull((395, 1000), (80, 60), (6, 0))],
             LIPS),
    "AU24": ([squash((500, 1002), (170, 45), 1002, 0.8), pull((395, 1000), (70, 50), (3, 3))],
             LIPS),
    "AU25": ([pull((500, 990), (150, 60), (0, -10), "upper"),
              pull((500, 1015), (150, 70), (0, 30), "lower")], LIPS),
    "AU26": ([pull((500, 1040), (280, 230), (0, 100), "lower"),
              pull((500, 990), (150, 60), (0, -6), "upper")], JAW),
    "AU27": ([pull((500, 1050), (280, 230), (0, 95), "lower"), pull((392, 1000), (90, 80), (10, 6)),
              pull((500, 985), (150, 60), (0, -6), "upper")], JAW),
    "AU28": ([squash((500, 1002), (170, 50), 1002, 0.9), pull((395, 1000), (80, 60), (5, 0))],
             LIPS),
    "AU38": ([pull((425, 850), (70, 60), (-9, -2))], ["nose_ground", "nose"]),
    # companions
    "AU43": ([squash((356, 620), (200, 400), 646, 0.9)], ["eyeball", "pupil", "lid"]),
    "AU63": ([pull((356, 622), (400, 400), (0, -9))], ["pupil"]),
    "AU64": ([pull((356, 622), (400, 400), (0, 7)), pull((356, 600), (130, 80), (0, 5), "above_eye")],
             ["pupil", "lid"]),
    "AU29": ([pull((500, 1008), (140, 40), (0, 18), "lower")], ["teeth", "interior"]),
}
# Not mirrored: both eyes turn the same way (subject's left = +X on the canvas).
GAZE = {
    "AU61": ([lambda p: np.tile([14.0, 0.0], (len(p), 1))], ["pupil"]),
    "AU62": ([lambda p: np.tile([-14.0, 0.0], (len(p), 1))], ["pupil"]),
}


def field_of(pulls, symmetric):
    def f(p):
        out = np.zeros_like(p)
        for g in pulls:
            out += g(p)
            if symmetric and getattr(g, "centre", (MID,))[0] != MID:
                out += mirrored(g)(p)
        return out
    return f


def samples(spec, instance, pattern_points):
    x0, y0, x1, y1 = spec.instance_box(instance)
    g = np.stack(np.meshgrid(np.linspace(x0, x1, 31), np.linspace(y0, y1, 31)), -1)
    pts = [g.reshape(-1, 2)]
    for p in pattern_points:
        q = p.copy()
        if instance == "left":
            q[:, 0] = 2 * MID - q[:, 0]
        pts.append(q[::2])
    return np.concatenate(pts)


def second_differences(shape):
    """The second differences of a control net ``shape = (l+1, m+1)`` along both axes.

    A matrix on the flattened net (row-major, as ``reshape``).
    """
    n0, n1 = shape
    idx = np.arange(n0 * n1).reshape(shape)
    rows = []
    triples = [*zip(idx[:-2].ravel(), idx[1:-1].ravel(), idx[2:].ravel(), strict=True),
               *zip(idx[:, :-2].ravel(), idx[:, 1:-1].ravel(), idx[:, 2:].ravel(), strict=True)]
    for a, b, c in triples:
        r = np.zeros(n0 * n1)
        r[[a, b, c]] = (1.0, -2.0, 1.0)
        rows.append(r)
    return np.array(rows).reshape(-1, n0 * n1)


def fit(spec, instance, field, pattern_points, lam=0.3, smooth=SMOOTH):
    """Least squares over the box and the patterns, regularised twice.

    Pulled towards the field sampled at the control points themselves, plus a thin-plate
    term on the control net (the second differences of the displacements along i and j,
    weight ``smooth``), which keeps the nets of large boxes from oscillating around a
    compact pull.
    """
    lat = spec.lattice(instance)
    p = samples(spec, instance, pattern_points)
    R = lat.weights_matrix(p)
    F = field(p)
    P = lat.rest_points.reshape(-1, 2)
    A = R.T @ R
    mu = lam * np.trace(A) / len(A)
    L = second_differences(spec.shape)
    T = L.T @ L
    nu = smooth * np.trace(A) / len(A) if len(L) else 0.0
    M = A + mu * np.eye(len(A)) + (nu * T if len(L) else 0.0)
    free = spec.free(instance).ravel()  # the pinned edges' control points stay at rest
    X = np.zeros((len(A), 2))
    X[free] = np.linalg.solve(M[np.ix_(free, free)], (R.T @ F + mu * field(P))[free])
    return X.reshape(spec.shape + (2,)) / np.array(spec.size)


def min_jacobian(spec, instance, D, n=61):
    lat = spec.lattice(instance)
    x0, y0, x1, y1 = lat.box
    g = np.stack(np.meshgrid(np.linspace(x0, x1, n), np.linspace(y0, y1, n)), -1)
    return lat.jacobian_det(g.reshape(-1, 2), D * np.array(spec.size)).min()


def fit_fold_free(spec, instance, field, pattern_points, margin=0.5):
    """The fit, pulled further towards the sampled field until the lattice cannot fold."""
    for lam in (0.3, 1.0, 3.0, 10.0, 1e9):
        D = fit(spec, instance, field, pattern_points, lam)
        if min_jacobian(spec, instance, D) >= margin:
            return D
    return D


def fmt_matrix(M):
    rows = ["[" + ", ".join(f"{v:.5f}".rstrip("0").rstrip(".").replace("-0", "-0")
                            if abs(v) >= 5e-6 else "0" for v in row) + "]" for row in M]
    return "[\n  " + ",\n  ".join(rows) + ",\n]"


def write(name, au, actions, folder):
    where = {"R": "the subject's right", "C": "midline"}[au.side]
    lines = [f"# {name} {au.facs_name} ({where}): {au.muscle}.",
             "# Relative control-point displacements d = (dx / W, dy / H) (Cai & Yu eq. 3) on each",
             "# class lattice of au_bank/lattices.toml: l+1 rows (i along x, left to right on the",
             "# canvas) of m+1 numbers (j along y, down). Written by au_bank/authoring/author.py;",
             "# this file is the source of truth.",
             f'au = "{name}"', ""]
    for cls, inst, D in actions:
        lines += ["[[action]]", f'class = "{cls}"']
        if inst is not None:
            lines.append(f'instance = "{inst}"')
        lines += [f"dx = {fmt_matrix(D[..., 0])}", f"dy = {fmt_matrix(D[..., 1])}", ""]
    (folder / f"{name}.toml").write_text("\n".join(lines))


def main():
    if "--pulls-only" not in sys.argv[1:]:
        raise SystemExit("author.py writes every action from its pulls, replacing the ones "
                         "fitted to the measured face; run fit_facekit.py fit (which refits "
                         "the hand-authored AUs from these pulls), or pass --pulls-only")
    bank = lianpu.PatternBank()
    specs = load_lattices(ROOT / "au_bank" / "lattices.toml")
    from lianpu.au.aubank import read_catalogue
    cat = read_catalogue(ROOT / "au_bank" / "action_units.toml")
    points = {c: [pts for p in bank.patterns(class_=c) for pts in p.flatten(1.0)]
              for c in specs}
    folder = ROOT / "au_bank" / "actions"
    folder.mkdir(exist_ok=True)
    for old in folder.glob("*.toml"):
        old.unlink()
    n = 0
    for table, symmetric in ((R_AUS, False), (C_AUS, True), (GAZE, False)):
        for name, (pulls, classes) in table.items():
            au = cat[name]
            field = field_of(pulls, symmetric)
            order = [c for c in specs if c in classes]
            assert len(order) == len(classes), (name, classes)
            actions = []
            for cls in order:
                spec = specs[cls]
                D = fit_fold_free(spec, spec.instances[0], field, points[cls])
                if au.side == "C" and spec.side == "centre":
                    D = 0.5 * (D + mirror_displacement(D))  # exactly symmetric
                actions.append((cls, None, D))
                if table is GAZE and spec.side == "right":
                    actions.append((cls, "left", fit_fold_free(spec, "left", field, points[cls])))
                if np.abs(D).max() < 1e-3:
                    print(f"warning: {name} barely moves {cls}")
                j = min_jacobian(spec, spec.instances[0], D)
                if j < 0.15:
                    print(f"warning: {name} on {cls}: Jacobian determinant down to {j:.2f}")
                n += 1
            write(name, au, actions, folder)
    print(f"wrote {len(list(folder.glob('*.toml')))} files, {n} stored actions")


if __name__ == "__main__":
    main()
