"""Authoring tool for the makeups added under issue 16 (the 谱式 the bank lacked).

Run from anywhere: ``python3 patterns/authoring/gen_new.py``. It writes only the pattern
SVGs registered below (it never touches the files ``gen.py`` writes). As with ``gen.py`` the
SVG files are the source of truth; this script records how they were first drawn.

Every shape is drawn inside the stored lattice box of its class (``au_bank/lattices.toml``),
so no new lattice is needed. One-sided patterns of the 歪脸 use ``data-side="left"``
(``patterns/SIDES.md``): drawn on the subject's left (X > 500) and bound to the left
instance of their class lattice.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from geom import arc_pts, ellipse, mirror, orient, reverse, smooth, stroke, to_d

ROOT = Path(__file__).resolve().parent.parent
BANK = []

LAYER = {"field": "field", "brow": "brow", "socket": "socket", "forehead": "forehead",
         "nose": "nose", "mouth_corner": "mouth", "cheek": "cheek", "eyeball": "eye",
         "pupil": "eye", "lid": "eye", "brow_ground": "ground", "eye_ground": "ground",
         "nose_ground": "ground"}
REGION = {"field": "field", "brow": "brow", "socket": "eye", "forehead": "forehead",
          "nose": "nose", "mouth_corner": "mouth", "cheek": "cheek", "brow_ground": "ground",
          "eye_ground": "ground", "nose_ground": "ground"}


def P(cls, pid, side, role, zh, en, paths, source, rule="nonzero"):
    BANK.append(dict(region=REGION[cls], cls=cls, id=pid, side=side, role=role, zh=zh, en=en,
                     paths=[orient(p) for p in paths], source=source, rule=rule))


def L(segs):
    """The mirror image of a right-side shape, for a pattern drawn on the left."""
    return mirror(segs)


def Lp(points):
    return [(1000 - x, y) for (x, y) in points]


def both(segs):
    return [orient(segs), orient(mirror(segs))]


def sym(half, corners=()):
    """Closed shape symmetric about X = 500 from right-half points listed top to bottom,
    the first and last on the midline."""
    right = list(half)
    left = [(1000 - x, y) for (x, y) in reversed(half[1:-1])]
    pts = right + left
    n = len(half)
    cs = list(corners) + [len(pts) - c for c in corners if 0 < c < n - 1]
    return smooth(pts, corners=[c % len(pts) for c in cs])


def rounded_rect(x0, y0, x1, y1, r):
    k = 0.5522847498 * r
    P0 = np.array
    segs = []
    pts = [((x0 + r, y0), (x1 - r, y0)), ((x1, y0 + r), (x1, y1 - r)),
           ((x1 - r, y1), (x0 + r, y1)), ((x0, y1 - r), (x0, y0 + r))]
    corners = [((x1 - r, y0), (x1 - r + k, y0), (x1, y0 + r - k), (x1, y0 + r)),
               ((x1, y1 - r), (x1, y1 - r + k), (x1 - r + k, y1), (x1 - r, y1)),
               ((x0 + r, y1), (x0 + r - k, y1), (x0, y1 - r + k), (x0, y1 - r)),
               ((x0, y0 + r), (x0, y0 + r - k), (x0 + r - k, y0), (x0 + r, y0))]
    for (a, b), c in zip(pts, corners):
        a, b = P0(a, float), P0(b, float)
        segs.append((a, a + (b - a) / 3, a + 2 * (b - a) / 3, b))
        segs.append(tuple(P0(q, float) for q in c))
    return segs


def ring(cx, cy, r_out, r_in):
    return [orient(ellipse(cx, cy, r_out)), reverse(orient(ellipse(cx, cy, r_in)))]


def arc_stroke(cx, cy, r, a0, a1, w, n=7):
    return stroke(arc_pts(cx, cy, r, a0, a1, n), [0] + [w] * (n - 2) + [0], n=11)


# ---------------------------------------------------------------- the face edge
def _outline():
    d = (ROOT / "field/field/zheng_lian.svg").read_text(encoding="utf-8")
    d = re.search(r' d="([^"]+)"', d).group(1)
    nums = [float(v) for v in re.findall(r"-?[0-9.]+", d)]
    p0 = np.array(nums[:2])
    segs = []
    rest = np.array(nums[2:]).reshape(-1, 6)
    for row in rest:
        c1, c2, p3 = row[:2], row[2:4], row[4:]
        segs.append((p0, c1, c2, p3))
        p0 = p3
    t = np.linspace(0, 1, 41)[:, None]
    pts = np.vstack([((1 - t) ** 3) * a + 3 * ((1 - t) ** 2) * t * b + 3 * (1 - t) * t * t * c
                     + t ** 3 * e for (a, b, c, e) in segs])
    return pts[pts[:, 0] < 500]


_EDGE = _outline()


def E(y, inset=4.0):
    """A point on the right edge of the painted face at height ``y`` (``inset`` inside)."""
    pts = _EDGE[(_EDGE[:, 1] > y - 60) & (_EDGE[:, 1] < y + 60)]
    order = np.argsort(pts[:, 1])
    return (round(float(np.interp(y, pts[order, 1], pts[order, 0])) + inset, 1), y)


SRC = "classic-makeups.md §4"

# ================================================================ 郑子明 (黑歪脸)
# classic-makeups.md §4 郑子明 [PN15][JUDUO][WDDH]; the side-by-side specification is [I]:
# the subject's left (+x, the viewer's right) is the scarred side.
S_Z = SRC + " 郑子明 [PN15][JUDUO]; left-vs-right [I]; shapes drawn for lianpu"
P("brow_ground", "wai_mei_di", "right", "white", "歪脸右眉白底", "slanting face right brow ground",
  [smooth([(478, 604), (474, 540), (446, 492), (396, 448), (330, 410), (258, 380), (196, 364),
           (146, 364), (130, 392), (150, 440), (204, 480), (272, 518), (350, 554), (420, 584)],
          corners=[0, 7])], S_Z)
P("brow_ground", "wai_mei_di_zuo", "left", "white", "歪脸左眉白底", "slanting face left (scarred) brow ground",
  [smooth([(524, 614), (526, 552), (560, 520), (620, 496), (700, 480), (780, 476), (846, 488),
           (878, 520), (856, 562), (790, 578), (720, 590), (640, 606), (570, 622)],
          corners=[0, 7])], S_Z)
SPINE_R = [(466, 560), (400, 520), (320, 478), (240, 440), (168, 402)]
P("brow", "sui_hua_mei", "right", "black", "碎花眉", "broken-flower brow",
  [stroke(SPINE_R, [22, 28, 26, 18, 0], n=11, caps=("round", "point")),
   stroke([(380, 470), (360, 452), (362, 432)], [0, 12, 0], n=7),
   stroke([(300, 432), (282, 414), (286, 394)], [0, 11, 0], n=7),
   orient(ellipse(440, 494, 9, 8))], S_Z)
P("brow", "sui_hua_mei_hong", "right", "accent", "碎花眉红心", "broken-flower brow red core",
  [stroke([(444, 546), (400, 520), (320, 478), (250, 444)], [6, 9, 8, 0], n=9,
          caps=("round", "point"))], S_Z)
BROW_L1 = [(532, 584), (562, 574), (588, 566)]
BROW_L2 = [(632, 556), (700, 546), (760, 540), (812, 532)]
P("brow", "wai_mei_zuo", "left", "black", "歪脸左眉", "slanting face left brow (cut by the scar)",
  [stroke(BROW_L1, [30, 34, 30], n=7, caps=("round", "round")),
   stroke(BROW_L2, [30, 30, 22, 0], n=11, caps=("round", "point"))], S_Z)
P("brow", "wai_mei_zuo_hong", "left", "accent", "歪脸左眉红心", "slanting face left brow red core",
  [stroke([(648, 554), (700, 546), (750, 541)], [8, 10, 0], n=7, caps=("round", "point"))], S_Z)
P("eye_ground", "wai_yan_di", "right", "white", "歪脸右眼白底", "slanting face right socket ground",
  [smooth([(490, 652), (472, 600), (420, 566), (340, 548), (260, 530), (190, 505), (146, 494),
           (138, 540), (160, 612), (212, 682), (292, 732), (382, 746), (452, 730), (488, 700)],
          corners=[6])], S_Z)
P("eye_ground", "wai_yan_di_zuo", "left", "white", "歪脸左眼白底", "slanting face left socket ground",
  [smooth([(512, 644), (530, 596), (590, 568), (680, 556), (770, 566), (842, 598), (876, 650),
           (876, 714), (844, 738), (740, 740), (640, 736), (560, 726), (520, 692)])], S_Z)
P("socket", "wai_yan_wo", "right", "black", "歪脸右眼窝", "slanting face right socket",
  [smooth([(480, 662), (455, 702), (380, 716), (300, 706), (230, 670), (185, 614), (160, 536),
           (214, 562), (282, 578), (360, 586), (430, 600), (470, 628)], corners=[0, 6])], S_Z)
P("socket", "wai_yan_wo_zuo", "left", "black", "歪脸左眼窝", "slanting face left socket (larger, drooping)",
  [smooth([(520, 660), (538, 616), (598, 588), (680, 580), (760, 592), (826, 628), (856, 690),
           (864, 780), (822, 772), (740, 764), (660, 752), (590, 730), (540, 700)],
          corners=[7])], S_Z)
# the 碎花 of the black face: a white scroll at the 印堂, leaning toward the scarred side,
# with two small white commas on the forehead and a red bead
P("forehead", "wai_yin_tang", "centre", "white", "歪印堂花", "leaning 印堂 scroll",
  [stroke([(488, 540), (494, 490), (510, 446), (532, 418), (552, 420), (552, 444), (536, 450)],
          [0, 24, 28, 24, 19, 14, 0], n=17),
   stroke([(440, 420), (424, 394), (432, 366), (452, 362)], [0, 17, 14, 0], n=9),
   stroke([(566, 384), (584, 362), (606, 362), (614, 382)], [0, 16, 13, 0], n=9)],
  S_Z + " (碎花 ornament [PN15]; shape [I])")
P("forehead", "wai_yin_tang_hong", "centre", "accent", "歪印堂红珠", "red bead on the 印堂 scroll",
  [ellipse(502, 472, 9, 9)], S_Z + " [I]")
P("nose_ground", "wai_bi_di", "centre", "white", "歪鼻白底", "leaning nose ground",
  [smooth([(500, 630), (474, 664), (468, 760), (446, 818), (420, 866), (436, 906), (482, 920),
           (536, 930), (586, 922), (600, 886), (582, 832), (552, 762), (528, 664)], corners=[0])],
  S_Z)
P("nose", "wai_bi_wo", "centre", "black", "歪鼻窝", "leaning nose socket",
  [ellipse(444, 860, 22, 15, rot=-20), ellipse(566, 880, 31, 20, rot=24),
   stroke([(502, 730), (506, 780), (520, 826), (540, 856)], [0, 9, 9, 0], n=9)], S_Z)
P("mouth_corner", "wai_zui", "right", "white", "歪嘴右", "slanting mouth right corner",
  [stroke([(432, 1004), (398, 1000), (374, 990), (360, 972)], [0, 16, 12, 0], n=11)], S_Z)
P("mouth_corner", "wai_zui_zuo", "left", "white", "歪嘴左", "slanting mouth left corner (pulled down)",
  [stroke([(566, 1010), (600, 1020), (622, 1044), (628, 1070)], [0, 18, 15, 0], n=11)], S_Z)


def claws(w):
    out = []
    for i in range(3):
        dx = 32 * i
        out.append(stroke([(602 + dx, 706 - 5 * i), (640 + dx, 800 - 5 * i),
                           (672 + dx, 890 - 6 * i), (694 + dx, 972 - 8 * i)],
                          [0, w, w * 0.9, 0], n=11))
    return out


def claws_up(w):
    """The claws' upper ends: through the gap of the left brow, down onto the socket."""
    return [stroke([(548 + 32 * i, 522 - 5 * i), (566 + 32 * i, 566 - 5 * i),
                    (580 + 32 * i, 596 - 5 * i)], [0, w, 0], n=9) for i in range(3)]


P("brow", "zhua_hen_shang_di", "left", "white", "眉上爪痕白边", "claw scar through the brow, white edge",
  claws_up(15), S_Z + " (the left brow cut in two by the scar)")
P("brow", "zhua_hen_shang", "left", "accent", "眉上爪痕", "claw scar through the brow",
  claws_up(7), S_Z + " (the left brow cut in two by the scar)")
P("cheek", "zhua_hen_di", "left", "white", "爪痕白边", "claw scar white edge",
  claws(17), S_Z + " (the orang-utan's claws)")
P("cheek", "zhua_hen", "left", "accent", "爪痕", "claw scar",
  claws(8), S_Z + " (the orang-utan's claws)")

# ================================================================ 蒋干 (文丑, 豆腐块)
S_J = SRC + " 蒋干 [GEBD][KATO2][CRIROLE]; shapes drawn for lianpu"
P("nose_ground", "fang_dou_fu", "centre", "white", "方豆腐块", "square tofu patch (文丑)",
  [rounded_rect(414, 590, 586, 762, 14)], S_J + " (square patch x = ±0.215, on the bridge)")
P("socket", "chou_san_jiao_wo", "right", "black", "丑三角眼窝", "clown triangle socket",
  [smooth([(456, 560), (460, 652), (360, 656), (258, 644), (300, 622), (384, 590)],
          corners=[0, 1, 3])], S_J + " (base on the lower lid, apex at the inner brow)")
P("brow", "chou_mei", "right", "black", "丑眉", "clown brow (short, thin)",
  [stroke([(450, 530), (404, 504), (344, 500), (298, 516)], [6, 13, 11, 0], n=9,
          caps=("round", "point"))], S_J)
P("cheek", "xiao_wen", "right", "black", "笑纹", "laugh lines",
  [stroke([(412, 848), (374, 880), (350, 936), (346, 1006)], [0, 10, 9, 0], n=11)],
  S_J + " (two curved lines on the laugh lines)")

# ================================================================ 金钱豹 (金象形脸)
S_B = SRC + " 金钱豹 [WDDH][CRI1]; shapes drawn for lianpu"
P("eye_ground", "bao_yan_di", "right", "white", "豹眼白底", "leopard eye ground",
  [ellipse(352, 624, 124, 92, rot=-8)], S_B)
P("socket", "bao_yan_wo", "right", "black", "豹眼窝", "leopard socket with tear line",
  [smooth([(472, 642), (450, 600), (400, 576), (340, 570), (280, 578), (230, 602), (204, 632),
           (238, 652), (292, 670), (350, 676), (408, 674), (444, 704), (452, 756), (442, 786),
           (466, 760), (478, 700)], corners=[6, 13])], S_B + " (cat tear lines [I])")
P("brow", "bao_mei", "right", "black", "豹眉", "leopard bristle brow",
  [smooth([(486, 572), (470, 532), (442, 508), (424, 466), (408, 500), (372, 482), (352, 436),
           (336, 470), (300, 454), (278, 404), (264, 446), (220, 430), (164, 396), (198, 452),
           (262, 492), (342, 522), (420, 550), (470, 588)],
          corners=[0, 3, 4, 6, 7, 9, 10, 12])], S_B)
HEAD = [(500, 248), (476, 246), (452, 224), (426, 178), (414, 246), (400, 300), (398, 362),
        (410, 420), (440, 470), (470, 494), (500, 500)]
P("forehead", "bao_tou_di", "centre", "accent", "豹头底", "leopard head ground",
  [sym(HEAD, corners=[0, 2, 3, 10])], S_B + " (leopard head on the forehead)")


def leopard_features():
    out = [orient(sym(HEAD, corners=[0, 2, 3, 10])),
           reverse(orient(sym([(500, 266), (474, 264), (450, 246), (434, 214), (426, 262),
                                (414, 306), (412, 362), (424, 414), (450, 456), (474, 478),
                                (500, 484)], corners=[0, 2, 3, 10])))]
    for s in (-1, 1):
        X = lambda dx: 500 + s * dx
        out.append(orient(smooth([(X(14), 352), (X(30), 334), (X(56), 336), (X(66), 352),
                                  (X(52), 364), (X(28), 364)], corners=[0, 3])))
        out.append(orient(stroke([(X(8), 438), (X(22), 450), (X(42), 446)], [0, 8, 0], n=7)))
        for (dx, dy, r) in ((48, 296, 9), (24, 280, 7), (58, 410, 7)):
            out.append(orient(ellipse(X(dx), dy, r, r)))
    out.append(orient(smooth([(476, 392), (524, 392), (510, 416), (500, 424), (490, 416)],
                             corners=[0, 1])))
    out.append(orient(stroke([(500, 426), (500, 440)], [8, 8], n=5, caps=("round", "round"))))
    return out


P("forehead", "bao_tou", "centre", "black", "豹头", "leopard head", leopard_features(),
  S_B + " (leopard head on the forehead)", rule="evenodd")


def coin(cx, cy):
    sq_o = [(cx - 20, cy - 20), (cx + 20, cy - 20), (cx + 20, cy + 20), (cx - 20, cy + 20)]
    sq_i = [(cx - 11, cy - 11), (cx + 11, cy - 11), (cx + 11, cy + 11), (cx - 11, cy + 11)]
    return [orient(ellipse(cx, cy, 58)), orient(ellipse(cx, cy, 47)),
            orient(smooth(sq_o, corners=range(4))), orient(smooth(sq_i, corners=range(4)))]


P("cheek", "jin_qian", "right", "black", "金钱", "coin (金钱)", coin(300, 818),
  S_B + " (coin figures on the cheeks)", rule="evenodd")
P("cheek", "bao_ban", "right", "black", "豹斑", "leopard spots",
  [ellipse(x, y, r) for (x, y, r) in ((226, 724, 8), (250, 904, 9), (232, 862, 7),
                                      (286, 950, 8), (372, 900, 8), (396, 760, 7),
                                      (246, 770, 6), (340, 744, 6))],
  S_B + " (his complex, ferocious pattern [WDDH]; spots [I])")
P("nose", "bao_bi", "centre", "black", "豹鼻", "leopard nose",
  [smooth([(456, 818), (544, 818), (526, 856), (500, 872), (474, 856)], corners=[0, 1]),
   stroke([(500, 866), (500, 900)], [10, 7], n=5, caps=("round", "round")),
   ellipse(436, 884, 7, 7), ellipse(416, 866, 6, 6), ellipse(420, 900, 6, 6),
   ellipse(564, 884, 7, 7), ellipse(584, 866, 6, 6), ellipse(580, 900, 6, 6)], S_B)
P("mouth_corner", "bao_zui", "right", "black", "豹嘴叉", "leopard mouth corner",
  [stroke([(440, 1004), (402, 1008), (372, 1028), (356, 1062)], [0, 20, 18, 0], n=11)], S_B)
P("mouth_corner", "liao_ya", "right", "white", "獠牙", "fang",
  [smooth([(384, 1016), (412, 1012), (392, 950)], corners=[0, 1, 2])], S_B + " [I]")

# ================================================================ 刘瑾 (红太监脸)
S_L = SRC + " 刘瑾 [HOW][CRI2][LFASC][SOHU]; shapes drawn for lianpu"
P("forehead", "xiao_yuan_guang", "centre", "white", "太监圆光", "eunuch's halo disc",
  [ellipse(500, 246, 52)], S_L + " (圆光 at (0, +0.62))")
P("forehead", "yuan_guang_quan", "centre", "black", "圆光墨圈", "halo rim",
  ring(500, 246, 60, 51), S_L, rule="evenodd")
P("forehead", "e_pang_wen", "centre", "black", "额胖纹", "forehead fat lines",
  [arc_stroke(cx, 478, r, 212, 328, 7) for cx in (420, 580) for r in (44, 66)],
  S_L + " (胖纹 above the brows)")
P("cheek", "tai_jian_pang_wen", "right", "black", "腮胖纹", "cheek fat lines (太监)",
  [arc_stroke(300, 800, r, 200, 340, 7) for r in (34, 56, 78)], S_L + " (胖纹 on the cheeks)")
P("eye_ground", "xi_yan_di", "right", "white", "细长眼白底", "long thin eye ground",
  [smooth([(472, 642), (440, 598), (360, 580), (270, 584), (186, 572), (226, 624), (290, 658),
           (370, 668), (442, 662)], corners=[0, 4])], S_L)
P("socket", "xi_chang_yan", "right", "black", "细长眼", "long thin eye outline",
  [smooth([(446, 634), (410, 600), (356, 591), (300, 595), (244, 592), (202, 584), (248, 622),
           (300, 648), (356, 654), (412, 650)], corners=[0, 5])], S_L + " (eyes thin and long)")
P("brow", "liu_jin_mei", "right", "black", "太监柳叶眉", "eunuch willow-leaf brow",
  [stroke([(468, 546), (424, 516), (356, 496), (284, 494), (226, 508), (194, 528)],
          [0, 13, 16, 13, 8, 0], n=13)], S_L + " (brows like willow leaves)")
P("nose_ground", "bai_bi_liang", "centre", "white", "白鼻梁", "white nose bridge",
  [sym([(500, 584), (488, 596), (484, 700), (480, 790), (472, 846), (500, 860)],
       corners=[0, 5])], S_L + " (a white nose bridge ⚠ [SOHU])")

# ================================================================ 杨戬 (金脸, 天眼)
S_Y = SRC + " 杨戬 [XQ4][TFT][PN29]; layout [I]; shapes drawn for lianpu"
ALM = lambda hw, hh: [(500, 312 - hh), (500 + hw * 0.9, 312 - hh * 0.45), (500 + hw, 312),
                      (500 + hw * 0.8, 312 + hh * 0.55), (500, 312 + hh),
                      (500 - hw * 0.8, 312 + hh * 0.55), (500 - hw, 312),
                      (500 - hw * 0.9, 312 - hh * 0.45)]
P("forehead", "tian_yan_huo", "centre", "accent", "天眼火焰", "third-eye flame",
  [smooth([(500, 196), (516, 236), (540, 226), (544, 268), (562, 300), (544, 352), (524, 396),
           (500, 424), (476, 396), (456, 352), (438, 300), (456, 268), (460, 226), (484, 236)],
          corners=[0, 1, 2, 13, 7])], S_Y)
P("forehead", "tian_yan_kuang", "centre", "black", "天眼眶", "third-eye outline",
  [smooth(ALM(36, 76), corners=[0, 4])], S_Y + " (vertical almond, black outline)")
P("forehead", "tian_yan_bai", "centre", "white", "天眼白", "third-eye white",
  [smooth(ALM(27, 64), corners=[0, 4])], S_Y + " (white lids)")
P("forehead", "tian_yan_tong", "centre", "black", "天眼瞳", "third-eye pupil",
  [ellipse(500, 314, 14, 20)], S_Y + " (black pupil)")
P("brow_ground", "shen_mei_di", "right", "white", "神眉白底", "god's brow ground",
  [smooth([(477, 600), (475, 540), (440, 490), (380, 440), (300, 392), (220, 352), (160, 330),
           (136, 350), (160, 396), (230, 446), (310, 500), (390, 548), (444, 580)],
          corners=[0, 7])], S_Y)
P("brow", "shen_mei", "right", "black", "神眉", "god's rising brow",
  [stroke([(470, 566), (420, 522), (340, 466), (250, 412), (170, 362)], [30, 36, 32, 22, 0],
          n=11, caps=("round", "point"))], S_Y)
P("brow", "shen_mei_hong", "right", "accent", "神眉红线", "god's brow red line",
  [stroke([(454, 552), (420, 522), (340, 466), (262, 418)], [8, 10, 9, 0], n=9,
          caps=("round", "point"))], S_Y)
P("eye_ground", "shen_yan_di", "right", "white", "神眼白底", "god's socket ground",
  [smooth([(492, 676), (470, 614), (410, 580), (330, 558), (250, 528), (180, 488), (150, 478),
           (150, 530), (186, 610), (240, 676), (320, 722), (410, 736), (470, 720)],
          corners=[6])], S_Y)
P("socket", "shen_yan_wo", "right", "black", "神眼窝", "god's pointed socket",
  [smooth([(482, 666), (450, 702), (370, 710), (290, 692), (230, 652), (184, 594), (158, 516),
           (220, 556), (300, 582), (380, 594), (440, 608), (474, 636)], corners=[0, 6])], S_Y)

# ================================================================ 廉颇 (老脸)
S_P = SRC + " 廉颇 [T45b][PN-LP]; old-face traits [PN7][QJF]; shapes drawn for lianpu"
P("brow", "chang_shou_mei", "right", "black", "寿眉", "old long-haired drooping brow",
  [stroke([(464, 546), (400, 508), (318, 498), (246, 526), (206, 566), (196, 594)],
          [14, 20, 18, 13, 8, 0], n=13, caps=("round", "point")),
   stroke([(446, 528), (384, 494), (306, 482), (240, 498), (204, 526)], [0, 9, 9, 7, 0], n=11),
   stroke([(430, 560), (370, 532), (300, 530), (250, 554), (230, 588)], [0, 8, 8, 6, 0], n=11)],
  S_P + " (老眉: drooping brows [QJF])")
P("socket", "chui_yun_yan_wo", "right", "black", "垂云眼窝", "old socket with cloud eye-bags",
  [smooth([(474, 612), (478, 670), (454, 704), (420, 714), (408, 752), (374, 772), (346, 748),
           (322, 730), (302, 758), (266, 774), (236, 752), (226, 716), (196, 690), (174, 640),
           (180, 592), (214, 564), (290, 566), (380, 580), (440, 590)], corners=[3, 7, 11])],
  S_P + " (lower lids like low-hanging clouds [PN7])")
P("socket", "chui_yun_xian", "right", "accent2", "垂云眼窝花线", "cloud socket ornament line",
  [stroke([(446, 690), (410, 700), (384, 736), (350, 748), (318, 716), (292, 744), (256, 752),
           (228, 700), (196, 660), (190, 612)], [0, 7, 7, 7, 7, 7, 7, 7, 6, 0], n=21)],
  S_P + " (花三块瓦老脸: an ornament line inside the socket [I])")
P("forehead", "tai_tou_wen", "centre", "black", "抬头纹", "forehead wrinkles",
  [stroke(arc_pts(500, 560, r, 243, 297, 7), [0, 6, 8, 8, 8, 6, 0], n=13)
   for r in (190, 236, 282)], S_P + " (wrinkles [I])")
P("cheek", "lao_zhou_wen", "right", "black", "老皱纹", "old cheek wrinkles",
  [stroke([(262, 784), (248, 850), (250, 920), (262, 972)], [0, 9, 8, 0], n=11),
   stroke([(414, 846), (384, 906), (362, 960), (350, 1004)], [0, 9, 8, 0], n=11),
   stroke([(210, 700), (236, 720), (252, 750)], [0, 7, 0], n=7)], S_P)

# ================================================================ 马武 (绿碎脸, 郝寿臣)
S_M = SRC + " 马武 [9M4] (郝寿臣's green 碎脸); ornament [I]; shapes drawn for lianpu"
SUI_FORE = [(500, 30), (345, 54), (228, 128), (160, 245), E(372), (188, 378), (214, 356),
            (246, 396), (276, 378), (312, 420), (344, 408), (378, 452), (410, 444), (440, 492),
            (458, 540), (470, 596), (500, 616)]
SUI_CHEEK = [E(640), (160, 690), (192, 668), (214, 710), (250, 694), (280, 734), (318, 720),
             (350, 752), (388, 738), (412, 762), (398, 806), (382, 852), (366, 900), (352, 950),
             (332, 986), (292, 1010), (242, 1030), E(1042), E(950), E(850), E(750)]
_fc = [4, 5, 7, 9, 11, 13]
_cc = [0, 1, 3, 5, 7, 9, 17]
P("field", "sui_lian", "centre", "main", "碎脸", "broken face (forehead and cheek fields)",
  [sym(SUI_FORE, corners=_fc), smooth(SUI_CHEEK, corners=_cc),
   mirror(smooth(SUI_CHEEK, corners=_cc))], S_M + "; 碎花脸 layout [PN12][HOW][TRKLW]")


def commas(spine_pts, size, width):
    out = []
    for (x, y, ang) in spine_pts:
        c, s = math.cos(math.radians(ang)), math.sin(math.radians(ang))
        T = lambda u, v: (x + c * u - s * v, y + s * u + c * v)
        out.append(stroke([T(-size, 0), T(0, -size * 0.25), T(size * 0.6, -size * 0.1),
                           T(size * 0.75, size * 0.35)], [width * 0.6, width, width * 0.7, 0],
                          n=9, caps=("round", "point")))
    return out


P("brow", "sui_mei", "right", "black", "碎眉", "broken brow (small pieces)",
  commas([(446, 542, 205), (384, 506, 208), (318, 470, 208), (252, 436, 208)], 40, 32)
  + [stroke([(220, 420), (190, 402), (166, 392)], [16, 10, 0], n=7, caps=("round", "point"))],
  S_M)
P("brow", "sui_mei_hong", "right", "accent", "碎眉红点", "broken brow red pieces",
  [ellipse(412, 548, 11, 8, rot=28), ellipse(348, 512, 11, 8, rot=28),
   ellipse(284, 478, 10, 7, rot=28)], S_M)
P("brow", "sui_mei_huang", "right", "accent2", "碎眉黄点", "broken brow yellow pieces",
  [ellipse(416, 496, 8, 7), ellipse(350, 462, 8, 7), ellipse(286, 428, 7, 6)], S_M)
P("socket", "sui_yan_wo", "right", "black", "碎眼窝", "broken socket",
  [smooth([(478, 658), (452, 698), (378, 710), (300, 700), (234, 668), (190, 618), (166, 560),
           (220, 580), (290, 590), (360, 594), (430, 604), (468, 628)], corners=[0, 6]),
   stroke([(244, 700), (218, 712), (198, 700)], [0, 12, 0], n=7),
   stroke([(330, 730), (304, 744), (282, 734)], [0, 11, 0], n=7),
   stroke([(424, 726), (400, 742), (378, 736)], [0, 11, 0], n=7),
   ellipse(176, 628, 10, 9)], S_M)
P("socket", "sui_yan_wo_hong", "right", "accent", "碎眼窝红线", "broken socket red line",
  [stroke([(452, 672), (380, 690), (300, 682), (234, 652), (196, 606)], [0, 8, 8, 7, 0], n=11)],
  S_M)
P("cheek", "sui_lian_wen", "right", "black", "碎脸纹", "broken-face cheek scrolls",
  commas([(240, 790, 60), (296, 850, 40), (352, 790, 120), (244, 912, 20), (312, 948, 150),
          (372, 870, 100), (290, 760, 170)], 28, 15)
  + [stroke([(396, 800), (390, 823), (384, 846)], [0, 9, 0], n=7),
     stroke([(376, 880), (370, 903), (364, 926)], [0, 9, 0], n=7),
     stroke([(356, 956), (347, 973), (338, 990)], [0, 9, 0], n=7)], S_M)
P("cheek", "sui_hua_dian", "right", "accent", "碎花红点", "broken-flower red dots",
  [ellipse(300, 800, 10, 9), ellipse(334, 904, 9, 8), ellipse(226, 850, 8, 8),
   ellipse(270, 980, 8, 7), ellipse(382, 760, 7, 7)], S_M)
P("nose", "sui_bi_wo", "centre", "black", "碎鼻窝", "broken nose socket",
  commas([(440, 860, 250), (560, 860, 290)], 30, 22)
  + [smooth([(500, 730), (516, 760), (500, 790), (484, 760)], corners=range(4)),
     ellipse(500, 812, 9, 9)], S_M)
P("forehead", "tong_tian_zhu", "centre", "black", "通天柱", "heaven-reaching pillar",
  [sym([(500, 120), (462, 124), (462, 300), (468, 460), (482, 554), (500, 588)],
       corners=[0, 1, 5])], S_M + " (black 通天 pillar on the forehead)")
P("forehead", "hu_wei_wen", "centre", "white", "虎尾纹", "tiger-tail lines",
  [stroke([(470, 244), (500, 232), (528, 240), (546, 262), (540, 290), (524, 298)],
          [0, 10, 10, 9, 8, 0], n=13)]
  + [stroke([(468, y + 10), (500, y), (532, y + 10)], [0, 13, 0], n=9) for y in (314, 380, 446)],
  S_M + " (four white lines, the top one curling down like a tiger tail)")


# ---------------------------------------------------------------- writer
def esc(s):
    return s.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


def write_all():
    for p in BANK:
        d = ROOT / p["region"] / p["cls"]
        d.mkdir(parents=True, exist_ok=True)
        attrs = {
            "xmlns": "http://www.w3.org/2000/svg", "viewBox": "0 0 1000 1250",
            "data-id": p["id"], "data-class": p["cls"], "data-region": p["region"],
            "data-layer": LAYER[p["cls"]], "data-side": p["side"], "data-role": p["role"],
            "data-name-zh": p["zh"], "data-name-en": p["en"], "data-source": p["source"],
        }
        head = "<svg " + " ".join(f'{k}="{esc(v)}"' for k, v in attrs.items()) + ">"
        d_all = " ".join(to_d(segs) for segs in p["paths"])
        body = (f"  <title>{esc(p['zh'])} {esc(p['en'])}</title>\n"
                f'  <path d="{d_all}" fill-rule="{p["rule"]}"/>')
        (d / f"{p['id']}.svg").write_text(f"{head}\n{body}\n</svg>\n", encoding="utf-8")
    return len(BANK)


if __name__ == "__main__":
    print(write_all(), "patterns written")
