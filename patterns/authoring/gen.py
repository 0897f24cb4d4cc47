"""Authoring tool: writes the pattern SVGs from key points (canvas.toml: canvas_from_facekit.py).

Run from anywhere: ``python3 patterns/authoring/gen.py``. The SVG files it writes are the
source of truth; this script only records how they were first drawn (key points, widths,
corners) so that a shape can be re-tuned and regenerated. Hand edits to an SVG are allowed;
re-running the script overwrites them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from geom import arc_pts, ellipse, mirror, orient, polygon, reverse, smooth, stroke, to_d

ROOT = Path(__file__).resolve().parent.parent
BANK = []

LAYER = {"field": "field", "ground": "ground", "brow": "brow", "socket": "socket",
         "forehead": "forehead", "nose": "nose", "mouth_corner": "mouth", "cheek": "cheek",
         "eyeball": "eye", "pupil": "eye", "lid": "eye", "teeth": "mouth_interior",
         "interior": "mouth_interior", "brow_ground": "ground", "eye_ground": "ground",
         "nose_ground": "ground"}


def P(region, cls, pid, side, role, zh, en, paths, source=None, rule="nonzero"):
    """Register a pattern. ``paths``: list of segment lists (one sub-path each)."""
    BANK.append(dict(region=region, cls=cls, id=pid, side=side, role=role, zh=zh, en=en,
                     paths=paths, source=source, rule=rule))


def sym(half_pts, corners_half=(), mid_corners=()):
    """Closed symmetric outline from the right-half points (X<=500) listed top to bottom,
    the first and last lying on the midline. Returns (points, corners)."""
    right = [np.array(p, float) for p in half_pts]
    left = [np.array([1000 - p[0], p[1]]) for p in reversed(half_pts[1:-1])]
    pts = right + left
    n = len(half_pts)
    corners = list(corners_half) + [len(pts) - (c - 0) for c in corners_half if 0 < c < n - 1]
    corners = [c % len(pts) for c in corners] + list(mid_corners)
    return pts, corners


def symsmooth(half_pts, corners_half=(), tension=1.0):
    pts, corners = sym(half_pts, corners_half)
    return orient(smooth(pts, corners, tension))


# ---------------------------------------------------------------- canvas
OUTLINE_HALF = [(500, 18), (345, 42), (222, 118), (146, 248), (110, 420), (100, 625),
                (110, 785), (146, 925), (218, 1065), (320, 1172), (420, 1228), (500, 1242)]
OUTLINE = symsmooth(OUTLINE_HALF)

LANDMARKS = {
    "crown_top": (500, 18), "hairline": (500, 312), "yin_tang": (500, 540),
    "brow_inner_r": (452, 530), "brow_outer_r": (220, 500), "brow_tip_painted_r": (180, 400),
    "temple_r": (132, 420), "ear_top_r": (100, 512),
    "eye_centre_r": (356, 625), "eye_inner_r": (432, 628), "eye_outer_r": (280, 618),
    "socket_inner_r": (478, 640), "socket_outer_r": (160, 560), "socket_bottom_r": (320, 720),
    "nose_bridge": (500, 640), "nose_tip": (500, 862), "nostril_wing_r": (420, 850),
    "subnasale": (500, 905), "mouth_centre": (500, 1000), "mouth_corner_r": (388, 1000),
    "upper_lip": (500, 985), "lower_lip": (500, 1020), "chin": (500, 1242),
    "face_edge_eye_r": (100, 625), "cheekbone_r": (200, 740), "jaw_r": (218, 1065),
}

# ---------------------------------------------------------------- 1 field (centre, main)
SRC_T = "Layout after 翁偶虹《脸谱概谈》 via classic-makeups.md §1; shapes drawn for lianpu"

P("field", "field", "zheng_lian", "centre", "main", "整脸", "full face",
  [OUTLINE], "classic-makeups.md §1 整脸 [PN1][PN2][PN3]")

def edge_x(y, inset=0.0):
    """X of the right-hand face outline at height y (plus ``inset`` toward the midline)."""
    t = np.linspace(0, 1, 33)[:, None]
    pts = np.vstack([((1 - t) ** 3) * a + 3 * ((1 - t) ** 2) * t * b + 3 * (1 - t) * t * t * c
                     + t ** 3 * d for (a, b, c, d) in OUTLINE])
    pts = pts[pts[:, 0] < 500]
    order = np.argsort(pts[:, 1])
    return float(np.interp(y, pts[order, 1], pts[order, 0])) + inset


def E(y, inset=3.0):
    return (round(edge_x(y, inset), 1), y)


# 三块瓦 skeleton (see classic-makeups.md §1): the white brow band sweeps from the 印堂 up and
# out to the temple; its upper edge is the lower edge of the forehead arch. The forehead tile
# runs a few units under the band (the brow ground, painted later, draws the visible edge) and
# leaves a narrow 印堂 pillar that ends in a point on the nose bridge. Each cheek tile is a
# rounded triangle: a pointed tip between the socket and the nose socket, the inner edge
# following the nose socket down to the mouth corner, a rounded sweep to the jaw, and the face
# edge; its top follows the eye socket at a white margin of ~32 units.
CROWN = [(500, 30), (345, 54), (228, 128), (160, 245)]
FOREHEAD_TILE = CROWN + [E(348), (182, 348), (250, 371), (322, 407), (390, 449), (440, 491),
                         (468, 532), (476, 584), (486, 624), (500, 654)]
CHEEK_TILE = [E(596), (146, 650), (192, 698), (262, 735), (345, 752), (406, 749), (434, 742),
              (402, 782), (374, 832), (357, 890), (342, 942), (322, 978), (282, 1004),
              (232, 1024), E(1036), E(950), E(850), E(750), E(670)]
P("field", "field", "zheng_san_kuai_wa", "centre", "main", "正三块瓦", "upright three-tile",
  [symsmooth(FOREHEAD_TILE, corners_half=[4, 13]),
   orient(smooth(CHEEK_TILE, corners=[0, 6, 11, 14])),
   orient(mirror(smooth(CHEEK_TILE, corners=[0, 6, 11, 14])))],
  SRC_T + " [PN4]")

# old three-tile: the band droops toward the temple, the cheek tiles hang lower under the
# eye-bags ("like low-hanging clouds")
LAO_FOREHEAD = CROWN + [E(382), (168, 392), (236, 398), (312, 410), (388, 436), (444, 474),
                        (472, 524), (482, 580), (490, 618), (500, 640)]
LAO_CHEEK = [E(690), (150, 735), (196, 782), (252, 800), (300, 790), (345, 806), (392, 796),
             (426, 776), (398, 818), (374, 866), (356, 922), (338, 972), (316, 1004),
             (270, 1034), (222, 1050), E(1055), E(960), E(860), E(770)]
P("field", "field", "lao_san_kuai_wa", "centre", "main", "老三块瓦", "old three-tile",
  [symsmooth(LAO_FOREHEAD, corners_half=[4, 13]),
   orient(smooth(LAO_CHEEK, corners=[0, 7, 12, 15])),
   orient(mirror(smooth(LAO_CHEEK, corners=[0, 7, 12, 15])))],
  SRC_T + " [PN7][QJF]")

# flowered three-tile: the same skeleton with ornamented edges: a scroll cusp on each side of
# the forehead arch, a narrower 印堂 flame, and a scalloped, hooked top on the cheek tiles
HUA_FOREHEAD = CROWN + [E(348), (180, 346), (236, 362), (280, 386), (300, 362), (318, 392),
                        (362, 424), (410, 458), (446, 494), (468, 540), (480, 596),
                        (490, 632), (500, 660)]
HUA_CHEEK = [E(600), (146, 654), (180, 694), (222, 716), (246, 700), (268, 732), (318, 750),
             (350, 736), (372, 756), (410, 752), (438, 736), (404, 784), (376, 834),
             (358, 892), (342, 944), (322, 980), (282, 1006), (232, 1026), E(1038), E(950),
             E(850), E(750), E(672)]
P("field", "field", "hua_san_kuai_wa", "centre", "main", "花三块瓦", "flowered three-tile",
  [symsmooth(HUA_FOREHEAD, corners_half=[4, 8, 16]),
   orient(smooth(HUA_CHEEK, corners=[0, 4, 7, 10, 15, 18])),
   orient(mirror(smooth(HUA_CHEEK, corners=[0, 4, 7, 10, 15, 18])))],
  SRC_T + " [PN5]")

SHIZI = [(500, 26), (400, 34), (420, 120), (455, 240), (466, 330), (466, 440), (470, 560),
         (478, 680), (482, 790), (490, 850), (500, 866)]
P("field", "field", "shi_zi_men", "centre", "main", "十字门", "cross-door (通天 strip)",
  [symsmooth(SHIZI, corners_half=[1])], SRC_T + " [PN8][XBH]")

# 钢叉: a spear tine and two outward-curving prongs on a crossbar, the shaft widening into an
# inverted triangle at the 印堂 that narrows down the nose bridge [XQ2]
GANGCHA = [(500, 66), (490, 150), (486, 232), (478, 262), (454, 246), (430, 206), (412, 140),
           (406, 210), (418, 262), (446, 296), (474, 314), (480, 380), (476, 450), (462, 512),
           (456, 548), (474, 590), (488, 650), (500, 712)]
P("field", "field", "gang_cha_lian", "centre", "main", "钢叉脸", "trident cross face (项羽)",
  [symsmooth(GANGCHA, corners_half=[0, 3, 6, 14, 17])],
  "classic-makeups.md §4 项羽 [XQ2]; shapes drawn for lianpu")

LIUFEN = [(500, 30), (470, 36), (462, 150), (458, 300), (452, 420), (420, 470), (350, 500),
          (260, 515), (180, 528), (104, 545), (100, 625), (110, 785), (146, 925), (218, 1065),
          (320, 1172), (420, 1228), (500, 1242)]
P("field", "field", "liu_fen_lian", "centre", "main", "六分脸", "six-tenths face",
  [symsmooth(LIUFEN, corners_half=[1, 9])], SRC_T + " [PN10][T45]")

PEACH = [(500, 505), (455, 440), (385, 400), (300, 400), (225, 445), (186, 530), (190, 640),
         (222, 750), (290, 845), (380, 905), (450, 932), (500, 948)]
P("field", "field", "hou_lian", "centre", "main", "猴脸倒栽桃", "monkey face inverted peach",
  [symsmooth(PEACH, corners_half=[0, 11])], "classic-makeups.md §4 孙悟空 [T45][PIX]")

YUANBAO = [(500, 30), (345, 54), (228, 128), (160, 245), (128, 380), (140, 520), (200, 500),
           (300, 470), (400, 470), (460, 500), (500, 520)]
P("field", "field", "yuan_bao_lian", "centre", "main", "元宝脸", "ingot face (forehead)",
  [symsmooth(YUANBAO, corners_half=[5])], SRC_T + " [CRI2]")

# ---------------------------------------------------------------- 2 grounds (white)
# 三块瓦 sockets (drawn here because the grounds are cut from them): the inner end sits on the
# nose bridge, the lower edge runs under the eye and the socket tapers to a point that aims
# at the temple, under the brow tip. 方角: a squared top-inner corner; 尖角: the inner corner
# (大眼角) drawn to a point toward the nose [QJF].
FANG = [(468, 590), (477, 632), (472, 680), (446, 706), (360, 718), (280, 706), (218, 672),
        (174, 616), (148, 552), (132, 490), (178, 505), (244, 526), (322, 551), (404, 574)]
JIAN = [(490, 670), (452, 707), (372, 720), (292, 713), (224, 682), (178, 628), (150, 562),
        (134, 490), (186, 510), (262, 536), (342, 563), (410, 592), (458, 628)]


def dilate(points, d, xmax=494.0):
    """Move each key point of a closed outline outward by ``d`` along its vertex normal."""
    p = np.asarray(points, float)
    sgn = 1.0 if 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]) > 0 else -1.0
    out = []
    for i in range(len(p)):
        t = p[(i + 1) % len(p)] - p[i - 1]
        t /= np.hypot(*t)
        nrm = np.array([t[1], -t[0]]) * sgn
        q = p[i] + nrm * d
        out.append((min(q[0], xmax), q[1]))
    return out


# the white brow band: its upper edge is the visible lower edge of the forehead arch
ZHI_DI = [(474, 522), (442, 481), (390, 439), (322, 397), (250, 361), (182, 338), E(336, 4),
          E(392, 4), E(446, 4), (160, 488), (225, 525), (300, 556), (380, 584), (440, 606),
          (476, 626), (477, 574)]
P("ground", "brow_ground", "zhi_mei_di", "right", "white", "直眉白底", "straight brow ground",
  [orient(smooth(ZHI_DI, corners=[0, 6, 8, 14]))], SRC_T + " [QJF]")
KUO_DI = [(474, 518), (440, 474), (385, 428), (315, 384), (245, 347), (185, 323), E(318, 4),
          E(385, 4), E(456, 4), (166, 500), (232, 536), (306, 562), (386, 588), (442, 608),
          (476, 628), (477, 572)]
P("ground", "brow_ground", "kuo_mei_di", "right", "white", "阔眉白底", "broad brow ground",
  [orient(smooth(KUO_DI, corners=[0, 6, 8, 14]))], SRC_T + " [PN5]")
P("ground", "brow_ground", "lao_mei_di", "right", "white", "老眉白底", "old drooping brow ground",
  [orient(smooth([(474, 600), (466, 520), (420, 470), (330, 440), (230, 440), (150, 460),
                  (112, 520), (115, 590), (150, 610), (200, 570), (290, 555), (380, 575),
                  (450, 615)], corners=[0]))], SRC_T + " [QJF][PN10]")
P("ground", "brow_ground", "shou_mei_di", "right", "white", "寿字眉白底", "longevity brow ground",
  [orient(smooth([(470, 560), (466, 420), (430, 375), (320, 350), (200, 350), (140, 380),
                  (130, 450), (160, 540), (250, 575), (380, 585), (460, 600)],
                 corners=[]))], "classic-makeups.md §4 项羽 [XQ2]")

EYE_C = np.array([356.0, 624.0])
P("ground", "eye_ground", "yan_di_xing", "right", "white", "杏眼白圈", "almond eye ring ground",
  [orient(smooth([(452, 632), (420, 596), (356, 580), (290, 588), (232, 582), (250, 612),
                  (282, 650), (356, 672), (424, 660)], corners=[0, 4]))],
  "classic-makeups.md §4 包拯 [PN2]; drawn for lianpu")
P("ground", "eye_ground", "yan_di_jian", "right", "white", "尖眼白底", "pointed eye-socket ground",
  [orient(smooth(dilate(JIAN, 24), corners=[0, 7]))], SRC_T + " [QJF]")
P("ground", "eye_ground", "yan_di_yuan", "right", "white", "圆眼白底", "round eye-socket ground",
  [orient(smooth([(488, 640), (462, 560), (390, 525), (290, 515), (200, 535), (155, 595),
                  (170, 675), (240, 732), (340, 750), (430, 725)], corners=[]))],
  SRC_T + " [QJF]")
P("ground", "eye_ground", "jin_yan_di", "right", "accent", "金眼圈底", "golden eye disc (火眼金睛)",
  [orient(smooth(arc_pts(350, 618, 98, 0, 360, 13)[:-1], tension=1.0))],
  "classic-makeups.md §4 孙悟空 [XQ4]")

P("ground", "nose_ground", "bi_di", "centre", "white", "白鼻底", "white nose ground",
  [symsmooth([(500, 600), (468, 640), (452, 740), (420, 790), (378, 850), (380, 920),
              (430, 955), (500, 962)])], SRC_T + " [XQ2]")
P("ground", "nose_ground", "dou_fu_kuai", "centre", "white", "豆腐块", "tofu patch (丑)",
  [symsmooth([(500, 585), (420, 590), (388, 620), (384, 760), (392, 880), (430, 905),
              (500, 910)], corners_half=[])], "opera-makeup.md §3.3 丑角脸 [phpsa]")

# ---------------------------------------------------------------- 3 brows (right, black)
SRC_B = "Brow names after [KUAI][CITS] in classic-makeups.md §2; shapes drawn for lianpu"
P("brow", "brow", "zhi_mei", "right", "black", "直眉", "straight brow",
  [stroke([(462, 552), (400, 514), (300, 457), (200, 402), (146, 372)], [34, 40, 34, 22, 0],
          caps=("round", "point"))], SRC_B + " [QJF]")
P("brow", "brow", "wo_can_mei", "right", "black", "卧蚕眉", "sleeping-silkworm brow",
  [stroke([(466, 548), (420, 512), (350, 486), (280, 480), (222, 470), (196, 452)],
          [34, 50, 56, 50, 40, 26], caps=("round", "round"))], SRC_B + " [FDK] 关羽")
P("brow", "brow", "bang_chui_mei", "right", "black", "棒槌眉", "club (pestle) brow",
  [stroke([(472, 552), (420, 520), (350, 478), (290, 440), (262, 422)],
          [18, 26, 40, 62, 60], caps=("round", "round"))], SRC_B + " [CRI1] 僧脸")

# bat wing: thick root, scalloped upper edge, tail up
FU = [(486, 582), (462, 520), (430, 480), (400, 500), (372, 452), (330, 470), (300, 418),
      (258, 430), (222, 380), (180, 358), (150, 330), (170, 395), (230, 450), (300, 495),
      (380, 545), (440, 590)]
P("brow", "brow", "fu_xing_mei", "right", "black", "蝠形眉", "bat-wing brow",
  [orient(smooth(FU, corners=[0, 3, 5, 7, 10]))], SRC_B + " [XQ1] 张飞")

DIE = [(488, 585), (470, 520), (430, 440), (370, 380), (290, 350), (215, 360), (170, 400),
       (200, 430), (260, 440), (235, 470), (250, 500), (330, 520), (410, 560), (450, 600)]
P("brow", "brow", "die_chi_mei", "right", "black", "蝶翅眉", "butterfly-wing brow",
  [orient(smooth(DIE, corners=[0, 8]))], SRC_B + " [XBH][PN8] 张飞 焦赞")


def bar(x0, y0, x1, y1, w):
    """Straight bar of width w from (x0,y0) to (x1,y1), square ends."""
    a, b = np.array([x0, y0], float), np.array([x1, y1], float)
    t = (b - a) / np.hypot(*(b - a))
    n = np.array([-t[1], t[0]]) * w / 2
    return orient(polygon([a + n, b + n, b - n, a - n]))


def glyph_shou(cx, cy, s, w, slant=0.0):
    """Stylised 寿 from bars in a unit box centred at (cx, cy), scale s, bar width w."""
    bars = [(-0.30, -0.46, 0.30, -0.46), (-0.42, -0.25, 0.42, -0.25), (-0.55, -0.04, 0.55, -0.04),
            (0.00, -0.60, 0.00, 0.10),
            (-0.40, 0.20, 0.50, 0.20), (0.22, 0.02, 0.22, 0.62), (0.22, 0.62, 0.05, 0.52),
            (-0.30, 0.38, -0.12, 0.50), (-0.50, 0.10, -0.28, 0.32)]
    out = []
    for (x0, y0, x1, y1) in bars:
        X0, Y0 = cx + s * (x0 + slant * y0), cy + s * y0
        X1, Y1 = cx + s * (x1 + slant * y1), cy + s * y1
        ext = w / 2 / s
        # extend bar ends so joins overlap
        d = np.array([x1 - x0, y1 - y0]); d = d / np.hypot(*d) * ext * s
        out.append(bar(X0 - d[0], Y0 - d[1], X1 + d[0], Y1 + d[1], w))
    return out


# 寿字眉: a long-form 寿 glyph laid along the brow line. The glyph's vertical axis is the brow
# spine, rising from the 印堂 to the temple; its horizontals (三横, the 寸 bar) cross the brow,
# its lower part is an angular meander, and the brow ends in a pointed flick.
SHOU_SPINE = [(476, 556), (430, 518), (364, 474), (290, 434), (220, 402), (160, 380)]


def brow_frame(spine):
    """(u, v) -> canvas point: u in 0..1 along ``spine``, v across it (+ toward the crown)."""
    s = _cr_sample_pts(spine)
    arc = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(s, axis=0).T))])
    arc /= arc[-1]
    tang = np.gradient(s, axis=0)
    tang /= np.hypot(*tang.T)[:, None]
    nor = np.stack([tang[:, 1], -tang[:, 0]], 1)      # points up-left for a spine running out
    if nor[len(nor) // 2, 1] > 0:
        nor = -nor

    def f(u, v):
        x = np.interp(u, arc, s[:, 0]), np.interp(u, arc, s[:, 1])
        n = np.interp(u, arc, nor[:, 0]), np.interp(u, arc, nor[:, 1])
        return (x[0] + v * n[0], x[1] + v * n[1])
    return f


def _cr_sample_pts(pts):
    from geom import _cr_sample
    return _cr_sample(pts, 24)


def frame_bar(f, u0, v0, u1, v1, w, L=380.0):
    """A bar of width ``w`` between two (u, v) points of a brow frame (square ends, extended
    by w/2 so that joins overlap)."""
    a, b = np.array(f(u0, v0)), np.array(f(u1, v1))
    t = (b - a) / np.hypot(*(b - a))
    a, b = a - t * w / 2, b + t * w / 2
    n = np.array([-t[1], t[0]]) * w / 2
    return orient(polygon([a + n, b + n, b - n, a - n]))


def shou_brow():
    f = brow_frame(SHOU_SPINE)
    segs = []
    # 丨 stem through the top of the glyph, springing from a rounded root at the 印堂
    segs.append(orient(stroke([f(0.0, 0), f(0.15, 0), f(0.32, 0), f(0.47, 0)], [34, 26, 22, 20],
                              n=9, caps=("round", "round"))))
    w = 19
    for (u, v0, v1) in [(0.17, -30, 34), (0.265, -24, 28), (0.36, -42, 44)]:   # 三横
        segs.append(frame_bar(f, u, v0, u, v1, w))
    # 寸-like lower part: long bar, a hooked vertical on the crown side, a meander below
    segs.append(frame_bar(f, 0.465, -44, 0.465, 42, w))
    segs.append(frame_bar(f, 0.465, 32, 0.74, 32, w))
    segs.append(frame_bar(f, 0.74, 32, 0.74, 8, w))
    segs.append(frame_bar(f, 0.55, -30, 0.665, -30, w))
    segs.append(frame_bar(f, 0.55, -30, 0.55, 4, w))
    segs.append(frame_bar(f, 0.665, -30, 0.665, 8, w))
    segs.append(orient(smooth([f(0.59, 14), f(0.61, 4), f(0.63, 14), f(0.61, 24)],
                              corners=[0, 1, 2, 3])))                     # 寸 dot
    # tail: the brow flicks out to a point at the temple
    segs.append(frame_bar(f, 0.79, -34, 0.79, 14, w))
    segs.append(orient(stroke([f(0.77, -10), f(0.85, -4), f(0.93, 6), f(1.0, 18)], [22, 20, 13, 0],
                              n=9, caps=("round", "point"))))
    return segs


P("brow", "brow", "shou_zi_mei", "right", "black", "寿字眉", "longevity-glyph brow",
  shou_brow(), SRC_B + " [XQ2] 项羽")
P("brow", "brow", "liu_ye_mei", "right", "black", "柳叶眉", "willow-leaf brow",
  [stroke([(462, 532), (420, 500), (350, 478), (280, 475), (230, 482)], [0, 14, 18, 12, 0])],
  SRC_B + " [ECB] 曹操")

HUO = [(488, 585), (462, 545), (420, 515), (410, 455), (388, 500), (350, 480), (330, 410),
       (305, 465), (272, 445), (240, 370), (228, 435), (190, 430), (140, 360), (160, 440),
       (220, 480), (300, 515), (380, 545), (440, 590)]
P("brow", "brow", "huo_yan_mei", "right", "black", "火焰眉", "flame brow",
  [orient(smooth(HUO, corners=[0, 3, 4, 6, 7, 9, 10, 12]))], SRC_B + " [I]")

TANG = stroke([(470, 548), (400, 500), (320, 460), (250, 430), (200, 420), (178, 445), (190, 500)],
              [22, 24, 20, 16, 14, 12, 0], n=13, caps=("round", "point"))
P("brow", "brow", "tang_lang_mei", "right", "black", "螳螂眉", "mantis brow",
  [TANG], SRC_B + " [JUDUO] 鲁智深 (shape [I])")
# 老眉 as an old "moth" brow (蛾眉) [T45]: a round dot at the 印堂 end, then a plump arched
# moth-wing body whose tail droops toward the temple
P("brow", "brow", "lao_mei", "right", "black", "老眉", "old drooping (moth) brow",
  [orient(ellipse(460, 550, 15, 14)),
   orient(stroke([(434, 536), (390, 506), (330, 486), (268, 488), (215, 506), (178, 540),
                  (160, 582)], [14, 30, 38, 34, 26, 16, 0], n=13, caps=("round", "point")))],
  SRC_B + " [QJF][T45]")
P("brow", "brow", "shao_zi_mei", "right", "white", "勺子眉", "ladle brow (包拯, knitted)",
  [stroke([(430, 520), (460, 500), (470, 462), (445, 440), (400, 452), (330, 470), (260, 482),
           (195, 492)], [0, 30, 40, 44, 42, 36, 26, 0], n=15, caps=("point", "point"))],
  "classic-makeups.md §4 包拯 [PN2][NANTO][KATO]")
YUN = [(486, 580), (466, 530), (440, 505), (412, 470), (380, 470), (378, 500), (350, 470),
       (320, 440), (290, 440), (282, 470), (250, 450), (212, 420), (178, 432), (200, 460),
       (260, 492), (340, 520), (410, 550), (450, 590)]
P("brow", "brow", "yun_mei", "right", "black", "云形眉", "cloud brow",
  [orient(smooth(YUN, corners=[0, 5, 9, 12]))], SRC_B + " [KUAI]")

# ---------------------------------------------------------------- 3 eye sockets (right, black)
SRC_S = "Socket names after [QJF][QZ][XBH] in classic-makeups.md §3; shapes drawn for lianpu"
P("eye", "socket", "fang_jiao_zhi_yan_wo", "right", "black", "方角直眼窝", "square straight socket",
  [orient(smooth(FANG, corners=[0, 9]))], SRC_S + " [I]")
P("eye", "socket", "jian_jiao_zhi_yan_wo", "right", "black", "尖角直眼窝", "pointed straight socket",
  [orient(smooth(JIAN, corners=[0, 7]))], SRC_S + " [QJF]")
P("eye", "socket", "yuan_yan_wo", "right", "black", "圆眼窝", "round socket",
  [orient(ellipse(340, 630, 138, 102, rot=-6))], SRC_S + " [QZ] 司马懿")
P("eye", "socket", "chui_jian_yan", "right", "black", "垂尖眼", "drooping pointed socket",
  [orient(smooth([(490, 664), (440, 700), (360, 716), (280, 724), (206, 746), (172, 770),
                  (180, 700), (196, 620), (260, 566), (360, 560), (440, 600)], corners=[0, 5]))],
  SRC_S + " [QZ] 纣王")
P("eye", "socket", "yao_zi_yan_wo", "right", "black", "腰子眼窝", "kidney socket",
  [orient(smooth([(470, 600), (478, 670), (440, 720), (350, 740), (250, 725), (182, 670),
                  (178, 590), (220, 548), (285, 560), (350, 582), (420, 575)]))],
  SRC_S + " [CRI1] 僧脸")
XIAO = [(490, 640), (470, 590), (420, 548), (340, 520), (250, 500), (175, 470), (150, 520),
        (180, 590), (230, 660), (300, 700), (350, 680), (400, 670), (450, 690), (482, 690)]
P("eye", "socket", "xiao_yan_wo", "right", "black", "笑眼窝", "smiling socket",
  [orient(smooth(XIAO, corners=[5, 13]))], SRC_S + " [XBH][XQ1] 张飞")
LAO = [(470, 600), (474, 680), (450, 712), (400, 720), (386, 756), (340, 770), (312, 742),
       (270, 760), (226, 748), (212, 712), (176, 680), (168, 600), (190, 540), (260, 540),
       (360, 560), (440, 575)]
P("eye", "socket", "lao_yan_wo", "right", "black", "老眼窝", "old socket (hanging eye-bag)",
  [orient(smooth(LAO, corners=[3, 6, 9]))], SRC_S + " [QJF][PN7]")
KU = [(488, 590), (478, 640), (440, 672), (380, 690), (320, 712), (260, 742), (214, 790),
      (212, 740), (176, 760), (192, 700), (236, 630), (300, 590), (380, 568), (445, 565)]
P("eye", "socket", "ku_sang_yan_wo", "right", "black", "哭丧眼窝", "weeping socket (down-slanting fish)",
  [orient(smooth(KU, corners=[6, 7, 8]))], SRC_S + " [XBH][XQ2] 项羽")
FENG = [(456, 640), (420, 598), (356, 580), (290, 584), (232, 566), (192, 540), (226, 592),
        (272, 646), (356, 668), (424, 660)]
P("eye", "socket", "dan_feng_yan", "right", "black", "丹凤眼", "phoenix eye outline",
  [orient(smooth(FENG, corners=[0, 5]))], SRC_S + " [HXSK][JJBK] 关羽")
SANJ = [(458, 636), (420, 606), (356, 596), (290, 600), (226, 612), (176, 618), (230, 634),
        (290, 654), (356, 660), (424, 654)]
P("eye", "socket", "san_jiao_yan", "right", "black", "三角眼", "three-corner eye outline",
  [orient(smooth(SANJ, corners=[0, 5]))], SRC_S + " [PN3] 曹操")
ring_o = orient(smooth(arc_pts(350, 618, 112, 0, 360, 13)[:-1]))
ring_i = reverse(orient(smooth(arc_pts(350, 618, 98, 0, 360, 13)[:-1])))
P("eye", "socket", "hou_yan_quan", "right", "black", "猴眼圈", "monkey eye ring",
  [ring_o, ring_i], "classic-makeups.md §4 孙悟空 [XQ4]", rule="nonzero")

# ---------------------------------------------------------------- 4 forehead (centre)
SRC_F = "Forehead emblems after opera-makeup.md §3.2 and classic-makeups.md §4"


def crescent(cx, cy, r, r2, dy, n=9):
    """Crescent opening upward: outer arc below, inner arc offset up by dy."""
    # horn tips where circles intersect
    # solve x^2+y^2=r^2, x^2+(y+dy)^2=r2^2  (inner centre at cy-dy)
    y = (r2 ** 2 - r ** 2 - dy ** 2) / (2 * dy)
    x = math.sqrt(max(r ** 2 - y ** 2, 1))
    a0 = math.degrees(math.atan2(y, x))
    a1 = 180 - a0
    outer = arc_pts(cx, cy, r, a0, a1, n)
    b0 = math.degrees(math.atan2(y + dy, -x))
    b1 = math.degrees(math.atan2(y + dy, x))
    inner = arc_pts(cx, cy - dy, r2, b0, b1 - 360 if b1 > b0 else b1, n)
    pts = outer + inner[1:-1]
    return orient(smooth(pts, corners=[0, n - 1]))


P("forehead", "forehead", "yue_ya", "centre", "white", "月牙", "crescent moon (包拯)",
  [crescent(500, 290, 74, 66, 30)], SRC_F + " [PN2][51DS]")
FLAME = [(500, 500), (455, 470), (440, 410), (462, 350), (470, 398), (486, 330), (478, 270),
         (500, 210)]
P("forehead", "forehead", "huo_yan", "centre", "accent", "火焰", "flame",
  [symsmooth(FLAME, corners_half=[0, 4, 7])], SRC_F + " [I]")


def taiji(cx, cy, r):
    k = KAP = 0.5522847498
    outer = orient(ellipse(cx, cy, r, r))
    inner = orient(ellipse(cx, cy, r - 7, r - 7))
    R = r - 7
    # yin fish: right half circle + S-curve of two half circles of radius R/2
    pts = []
    for a in np.linspace(-90, 90, 7):
        pts.append((cx + R * math.cos(math.radians(a)), cy + R * math.sin(math.radians(a))))
    for a in np.linspace(90, 270, 5)[1:]:
        pts.append((cx + R / 2 * math.cos(math.radians(a)), cy + R / 2 + R / 2 * math.sin(math.radians(a))))
    for a in np.linspace(90, -90, 5)[1:-1]:
        pts.append((cx + R / 2 * math.cos(math.radians(a)), cy - R / 2 + R / 2 * math.sin(math.radians(a))))
    fish = orient(smooth(pts, corners=[0]))
    eye_hole = orient(ellipse(cx, cy + R / 2, R / 7, R / 7))
    dot = orient(ellipse(cx, cy - R / 2, R / 7, R / 7))
    return [outer, inner, fish, eye_hole, dot]


P("forehead", "forehead", "tai_ji", "centre", "black", "太极", "taiji (yin-yang)",
  taiji(500, 300, 64), SRC_F + " 姜维 [PN4][PULP][GFT]", rule="evenodd")
P("forehead", "forehead", "shou_zi", "centre", "black", "寿字", "longevity glyph",
  glyph_shou(500, 300, 120, 16), SRC_F + " [I]")
P("forehead", "forehead", "tong_tian_wen", "centre", "black", "通天纹", "heaven-reaching stripe",
  [symsmooth([(500, 80), (482, 90), (480, 200), (486, 400), (490, 560), (500, 590)],
             corners_half=[1])], SRC_F + " [PN8][XBH]")
P("forehead", "forehead", "yuan_guang", "centre", "white", "圆光", "halo disc",
  [orient(ellipse(500, 300, 68, 68))], SRC_F + " 太监脸/姜维 ground")
P("forehead", "forehead", "she_li_zhu", "centre", "accent", "舍利珠", "relic bead",
  [orient(ellipse(500, 400, 30, 30))], SRC_F + " [CRI1] 僧脸")


def hooks():
    """护手双钩: two hook swords back to back, blades up, the crooks curling outward, each
    with a crescent hand-guard (护手月牙) and a pointed pommel."""
    out = []
    for sgn in (-1, 1):
        X = lambda dx: 500 + sgn * dx
        blade = [(X(7), 566), (X(10), 500), (X(14), 420), (X(18), 340), (X(22), 280),
                 (X(30), 240), (X(48), 218), (X(68), 222), (X(82), 240), (X(84), 264),
                 (X(74), 280)]
        out.append(orient(stroke(blade, [0, 12, 13, 12, 11, 11, 10, 9, 8, 6, 0], n=17)))
        # the crook's barb: a short spur on the outer side of the bend
        out.append(orient(stroke([(X(26), 262), (X(40), 270), (X(50), 290)], [10, 7, 0], n=7,
                                 caps=("round", "point"))))
        # crescent guard, horns up, across the grip
        out.append(orient(stroke([(X(-4), 452), (X(4), 472), (X(18), 480), (X(34), 472),
                                  (X(46), 450)], [0, 8, 11, 8, 0], n=11)))
    return out


P("forehead", "forehead", "shuang_gou", "centre", "accent", "双钩", "paired hooks (窦尔敦)",
  hooks(), SRC_F + " 窦尔敦 [PN5][56TV]")


def halberds():
    """双戟: two halberds crossed saltire-wise: slim shafts, a leaf-shaped spear point, a
    crescent blade (月牙) on the outer side and a small cross-guard under it."""
    out = []
    for sgn in (-1, 1):
        a = np.array([500 + sgn * 64, 566.0])          # butt
        b = np.array([500 - sgn * 44, 250.0])          # top of the shaft
        d = (b - a) / np.hypot(*(b - a))
        nrm = np.array([-d[1], d[0]])
        if np.dot(nrm, [-sgn, 0]) < 0:                # the blade faces outward: toward -sgn X
            nrm = -nrm
        P_ = lambda t, o=0.0: tuple(b + d * t + nrm * o)
        out.append(orient(stroke([tuple(a - d * 6), tuple(a + (b - a) * 0.5), P_(0)], [0, 12, 11],
                                 n=9, caps=("point", "round"))))
        # leaf spear point
        out.append(orient(smooth([P_(66), P_(30, 11), P_(6, 8), P_(-2), P_(6, -8), P_(30, -11)],
                                 corners=[0])))
        # crescent blade on the outer side, horns pointing outward-up and outward-down
        out.append(orient(smooth([P_(-8, 6), P_(4, 26), P_(20, 46), P_(2, 38), P_(-24, 30),
                                  P_(-48, 40), P_(-32, 22), P_(-24, 6)], corners=[2, 5])))
        # cross-guard
        out.append(orient(stroke([P_(-40, -14), P_(-40, 0), P_(-40, 14)], [5, 8, 5], n=5,
                                 caps=("round", "round"))))
    return out


P("forehead", "forehead", "shuang_ji", "centre", "black", "双戟", "paired halberds (典韦)",
  halberds(), SRC_F + " 典韦 [DYJ][JUKE]")
CLOUD = [(420, 330), (400, 290), (420, 250), (460, 250), (470, 215), (510, 200), (545, 220),
         (560, 250), (595, 255), (610, 290), (590, 325), (550, 320), (530, 300), (540, 280),
         (520, 285), (515, 310), (480, 330)]
CLOUD = [(505 + (x - 505) * 1.35, 265 + (y - 265) * 1.35) for (x, y) in CLOUD]
P("forehead", "forehead", "jin_dou_yun", "centre", "accent", "筋斗云", "somersault cloud (孙悟空)",
  [orient(smooth(CLOUD, corners=[11, 13]))], SRC_F + " [TCMB]")
P("forehead", "forehead", "yin_tang_wen", "centre", "black", "印堂纹", "frown lines between the brows",
  [orient(stroke([(478, 560), (470, 500), (474, 440), (482, 400)], [0, 8, 6, 0])),
   orient(stroke([(522, 560), (530, 500), (526, 440), (518, 400)], [0, 8, 6, 0])),
   orient(stroke([(456, 550), (440, 505), (438, 470)], [0, 7, 0])),
   orient(stroke([(544, 550), (560, 505), (562, 470)], [0, 7, 0]))], SRC_F + " 曹操 [ECB]")

# ---------------------------------------------------------------- 4 nose (centre, black)
SRC_N = "鼻窝 after [QJF] in classic-makeups.md §3; shapes drawn for lianpu"


def both(segs):
    return [orient(segs), orient(mirror(segs))]


P("nose", "nose", "yuan_bi_wo", "centre", "black", "圆鼻窝", "round nose socket",
  both(smooth([(452, 800), (418, 806), (396, 838), (402, 880), (440, 900), (480, 896),
               (470, 872), (450, 850)])) , SRC_N + " round sockets: low and straight")
P("nose", "nose", "jian_bi_wo", "centre", "black", "尖鼻窝", "pointed nose socket",
  both(smooth([(462, 730), (450, 790), (412, 820), (398, 862), (420, 896), (470, 898),
               (462, 868), (440, 852), (450, 818)], corners=[0])),
  SRC_N + " pointed sockets: higher, cut into the wing")
P("nose", "nose", "hua_bi_wo", "centre", "black", "花鼻窝", "ornamented nose socket",
  both(smooth([(470, 760), (446, 780), (446, 810), (420, 800), (398, 830), (402, 880),
               (440, 902), (480, 896), (466, 868), (444, 858), (438, 836), (462, 826),
               (474, 800)], corners=[0, 3])), SRC_N + " 僧道脸/花三块瓦 [CRI1]")
P("nose", "nose", "xiao_bi_wo", "centre", "black", "小鼻窝", "small nostril marks",
  both(smooth([(440, 826), (416, 840), (410, 872), (436, 892), (468, 890), (446, 874),
               (432, 858)], corners=[0, 5])), SRC_N + " 整脸 [PN1]")
P("nose", "nose", "fan_bi_kong", "centre", "black", "翻鼻孔", "up-turned nostrils (猴)",
  both(ellipse(466, 858, 20, 15, rot=-25)) +
  both(stroke([(480, 790), (440, 806), (416, 842), (426, 880)], [0, 10, 10, 0])),
  "classic-makeups.md §4 孙悟空 [T45]")

# ---------------------------------------------------------------- 4 mouth corners (right)
SRC_M = "嘴叉 after opera-makeup.md §3.2; shapes drawn for lianpu"
P("mouth", "mouth_corner", "qiao_zui", "right", "black", "翘嘴", "up-turned mouth corner",
  [stroke([(420, 1004), (392, 1000), (366, 988), (346, 962), (350, 940)], [0, 16, 18, 14, 0],
          n=11)], SRC_M + " 张飞 [YAMA][XBH]")
P("mouth", "mouth_corner", "chui_zui", "right", "black", "垂嘴", "down-turned mouth corner",
  [stroke([(420, 1000), (392, 1004), (368, 1018), (352, 1046), (352, 1072)], [0, 16, 18, 14, 0],
          n=11)], SRC_M + " 项羽 [XQ2][XBH]")
P("mouth", "mouth_corner", "zhi_zui_cha", "right", "black", "直嘴叉", "straight mouth corner",
  [stroke([(424, 1001), (392, 1002), (360, 1008), (334, 1016)], [0, 14, 12, 0], n=9)],
  SRC_M)
# 花嘴叉: one tapered band from the mouth corner that rolls up into a small scroll (卷云)
HZC = [(424, 1001), (398, 1001), (374, 994), (357, 976), (355, 954), (368, 940), (386, 942),
       (392, 957), (382, 968)]
P("mouth", "mouth_corner", "hua_zui_cha", "right", "black", "花嘴叉", "ornamented mouth corner",
  [orient(stroke(HZC, [0, 12, 17, 19, 18, 15, 12, 9, 0], n=17))], SRC_M + " 僧道脸 [CRI1]")
P("mouth", "mouth_corner", "jian_zui", "right", "black", "尖嘴", "pointed mouth (猴)",
  [stroke([(500, 948), (450, 958), (400, 985), (410, 1025), (455, 1062), (500, 1090)],
          [0, 16, 18, 18, 14, 0], n=13)], "classic-makeups.md §4 孙悟空 [T45]")

# ---------------------------------------------------------------- 4 cheek (right)
SRC_C = "腮/纹 after opera-makeup.md §3.2; shapes drawn for lianpu"
P("cheek", "cheek", "lao_wen", "right", "black", "老纹", "old-age drooping line",
  [stroke([(262, 690), (240, 760), (236, 840), (250, 920)], [0, 14, 12, 0], n=9)],
  SRC_C + " [PN7][READKE]")
P("cheek", "cheek", "sai_hong", "right", "accent", "腮红", "pink cheek spot",
  [orient(ellipse(268, 860, 62, 56))], SRC_C + " 姚期 [PN8][MASU]")
P("cheek", "cheek", "fa_ling_wen", "right", "black", "法令纹", "nasolabial line",
  [stroke([(414, 842), (388, 900), (362, 960), (346, 1010)], [0, 10, 8, 0], n=9)],
  SRC_C + " 项羽 [XQ2]; 整脸 muscle line [PN1]")
P("cheek", "cheek", "ji_wen", "right", "black", "肌纹", "cheekbone muscle line",
  [stroke([(236, 692), (268, 730), (320, 752), (372, 758)], [0, 9, 8, 0], n=9),
   stroke([(414, 842), (390, 896), (366, 950), (350, 990)], [0, 9, 7, 0], n=9)],
  SRC_C + " 整脸 [PN1][PN3]")
P("cheek", "cheek", "pang_wen", "right", "black", "胖纹", "plump (eunuch) lines",
  [stroke([(360, 780), (300, 790), (250, 830), (240, 890)], [0, 9, 9, 0], n=9),
   stroke([(360, 830), (310, 840), (280, 880), (278, 930)], [0, 8, 8, 0], n=9)],
  SRC_C + " 太监脸 [opera-makeup.md §3.3]")
P("cheek", "cheek", "po_lian_dian", "right", "black", "破脸痣", "breaking mole (破脸)",
  [orient(ellipse(404, 756, 11, 10))], "classic-makeups.md §4 关羽 [JJBK][JUKE]")

# ---------------------------------------------------------------- 5 eyes (right)
ALMOND = [(432, 628), (400, 604), (356, 596), (310, 600), (280, 618), (310, 644), (356, 652),
          (402, 646)]
P("eye", "eyeball", "yan_qiu", "right", "eye_white", "眼白", "eye white",
  [orient(smooth(ALMOND, corners=[0, 4]))], "anatomy; classic-makeups.md §0 landmarks")
NARROW = [(432, 628), (400, 612), (356, 606), (308, 608), (276, 612), (310, 634), (356, 640),
          (402, 636)]
P("eye", "eyeball", "yan_qiu_xi", "right", "eye_white", "细长眼白", "narrow eye white",
  [orient(smooth(NARROW, corners=[0, 4]))], "classic-makeups.md §3 凤眼/三角眼")
P("eye", "pupil", "tong_kong", "right", "pupil", "瞳仁", "pupil",
  [orient(ellipse(356, 623, 21, 21))], "anatomy")
P("eye", "pupil", "tong_kong_xiao", "right", "pupil", "小瞳仁", "small pupil",
  [orient(ellipse(356, 623, 14, 14))], "anatomy")
P("eye", "lid", "shang_jian", "right", "black", "上眼睑", "upper lid line",
  [stroke([(436, 630), (400, 602), (356, 593), (308, 597), (274, 618)], [0, 8, 9, 8, 0], n=11)],
  "anatomy")
P("eye", "lid", "feng_jian", "right", "black", "凤眼睑", "phoenix lid line (swept tail)",
  [stroke([(436, 630), (400, 606), (356, 600), (306, 604), (266, 598), (236, 578)],
          [0, 7, 8, 8, 6, 0], n=11)], "classic-makeups.md §3 丹凤眼 [HXSK]")

# ---------------------------------------------------------------- 5 mouth interior (centre)
P("mouth", "interior", "kou_qiang", "centre", "mouth", "口腔", "mouth opening",
  [symsmooth([(500, 994), (440, 994), (396, 1001), (440, 1008), (500, 1011)],
             corners_half=[2])], "anatomy; classic-makeups.md §0")
P("mouth", "teeth", "ya_chi", "centre", "teeth", "牙齿", "upper teeth",
  [symsmooth([(500, 995), (446, 995.5), (418, 999), (446, 1002), (500, 1003)],
             corners_half=[2])], "anatomy")


# ---------------------------------------------------------------- writer
def esc(s):
    return s.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


def write_all():
    n = 0
    for p in BANK:
        d = ROOT / p["region"] / p["cls"]
        d.mkdir(parents=True, exist_ok=True)
        layer = LAYER[p["cls"]] if p["region"] != "ground" else "ground"
        attrs = {
            "xmlns": "http://www.w3.org/2000/svg", "viewBox": "0 0 1000 1250",
            "data-id": p["id"], "data-class": p["cls"], "data-region": p["region"],
            "data-layer": layer, "data-side": p["side"], "data-role": p["role"],
            "data-name-zh": p["zh"], "data-name-en": p["en"],
        }
        if p["source"]:
            attrs["data-source"] = p["source"]
        head = "<svg " + " ".join(f'{k}="{esc(v)}"' for k, v in attrs.items()) + ">"
        body = [f"  <title>{esc(p['zh'])} {esc(p['en'])}</title>"]
        # all sub-paths of a pattern in one <path>, so holes (winding / evenodd) work
        d_all = " ".join(to_d(segs) for segs in p["paths"])
        body.append(f'  <path d="{d_all}" fill-rule="{p["rule"]}"/>')
        (d / f"{p['id']}.svg").write_text(head + "\n" + "\n".join(body) + "\n</svg>\n",
                                          encoding="utf-8")
        n += 1
    # canvas.toml (and field/field/zheng_lian.svg, the egg-era fields) now come from the
    # ICT FaceKit head: canvas_from_facekit.py, then refit_fields.py on the fields this
    # script has just rewritten to the old egg (see README.md). OUTLINE and LANDMARKS above
    # are the egg-era canvas, kept because the key points below are placed against it.
    return n


if __name__ == "__main__":
    print(write_all(), "patterns written")
