"""Issue 16's redrawing of the classic makeups' patterns (authoring only).

Run ``python3 patterns/authoring/rework16.py`` (with lianpu importable). It writes only the
pattern files defined below, with the same writer as ``gen.py`` (whose other patterns it
leaves alone): the sockets carried to the temple, the 花三块瓦 ornament (red, yellow and white
inside black brows, sockets and nose sockets), the weapons standing in the 印堂, and each
character's own brows, eyes and marks. As with ``gen.py``, the SVG files are the source of
truth; re-running this script overwrites hand edits to the files it writes.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gen  # noqa: E402  (registers the egg-era bank; cleared below)
from geom import arc_pts, ellipse, mirror, orient, smooth, stroke  # noqa: E402

gen.BANK.clear()
P = gen.P
ROOT = gen.ROOT


def _face_edge():
    """X of the painted face's right edge as a function of Y (the FaceKit outline)."""
    d = re.search(r'<path d="([^"]*)"',
                  (ROOT / "field/field/zheng_lian.svg").read_text("utf-8")).group(1)
    nums = [tuple(map(float, t.split(","))) for t in re.findall(r"-?[\d.]+,-?[\d.]+", d)]
    pts, cur = [], nums[0]
    for i in range(1, len(nums) - 2, 3):
        a, b, c, e = map(np.array, (cur, nums[i], nums[i + 1], nums[i + 2]))
        for t in np.linspace(0, 1, 24):
            pts.append((1 - t) ** 3 * a + 3 * (1 - t) ** 2 * t * b + 3 * (1 - t) * t * t * c + t ** 3 * e)
        cur = nums[i + 2]
    pts = np.array(pts)
    pts = pts[pts[:, 0] < 500]
    o = np.argsort(pts[:, 1])
    return lambda y, inset=4.0: float(np.interp(y, pts[o, 1], pts[o, 0])) + inset


EDGE = _face_edge()


def E(y, inset=4.0):
    return (round(EDGE(y, inset), 1), y)


def both(segs):
    return [orient(segs), orient(mirror(segs))]


SRC_S = "Socket names after [QJF][QZ][XBH] in classic-makeups.md §3; shapes drawn for lianpu"
SRC_B = "Brow names after [KUAI][CITS] in classic-makeups.md §2; shapes drawn for lianpu"
SRC_O = ("花三块瓦 ornament after classic-makeups.md §1 [PN5] and §4 (colours [SGJ] for 典韦, "
         "[I] for 窦尔敦); shapes drawn for lianpu")
SRC_F = "Forehead emblems after opera-makeup.md §3.2 and classic-makeups.md §4"

# ------------------------------------------------------------------ 三块瓦 sockets to the temple
# The tail runs up under the brow tip to the temple, where the white band meets the face edge.
FANG = [(468, 590), (479, 634), (474, 686), (446, 716), (360, 730), (274, 718), (204, 684),
        (156, 626), (126, 552), (112, 470), (166, 490), (236, 518), (320, 546), (404, 572)]
P("eye", "socket", "fang_jiao_zhi_yan_wo", "right", "black", "方角直眼窝", "square straight socket",
  [orient(smooth(FANG, corners=[0, 9]))], SRC_S + " [I]; tail to the temple")
JIAN = [(492, 672), (452, 712), (370, 728), (288, 720), (218, 688), (170, 632), (138, 560),
        (114, 468), (174, 494), (256, 528), (340, 560), (410, 592), (460, 630)]
P("eye", "socket", "jian_jiao_zhi_yan_wo", "right", "black", "尖角直眼窝", "pointed straight socket",
  [orient(smooth(JIAN, corners=[0, 7]))], SRC_S + " [QJF]; tail to the temple")
# 典韦: the 花 socket: its lower edge breaks into a hooked scroll under the eye, the tail to the temple
GOU = [(470, 600), (480, 648), (466, 700), (424, 724), (392, 712), (380, 736), (340, 744),
       (300, 722), (240, 716), (190, 688), (150, 630), (124, 556), (112, 472), (172, 498),
       (244, 528), (328, 556), (410, 580)]
P("eye", "socket", "gou_wen_yan_wo", "right", "black", "勾纹眼窝", "hooked ornamented socket (花三块瓦)",
  [orient(smooth(GOU, corners=[0, 4, 7, 12]))], SRC_S + " 典韦 [SGJ]: busier socket lines")
# 程咬金: a rounder socket, the inner corner (大眼角) round [QJF], a blunt lifted tail
YUANJ = [(462, 600), (478, 650), (462, 704), (400, 732), (310, 734), (230, 712), (170, 664),
         (136, 600), (122, 530), (150, 508), (212, 522), (290, 548), (380, 566), (440, 580)]
P("eye", "socket", "yuan_jiao_yan_wo", "right", "black", "圆角眼窝", "round-cornered socket",
  [orient(smooth(YUANJ, corners=[]))], SRC_S + " round inner corner [QJF]; 程咬金 [I]")

# ornament inside the sockets: a red line along the upper edge (the eye is painted over the
# middle), a white crescent under the eye
P("eye", "socket", "fang_jiao_hong_xian", "right", "accent", "眼窝红线", "red line in the socket",
  [orient(stroke([(452, 600), (400, 586), (320, 564), (236, 536), (170, 510), (132, 488)],
                 [0, 12, 14, 12, 9, 0], n=13))], SRC_O)
P("eye", "socket", "jian_jiao_hong_xian", "right", "accent", "尖眼窝红线", "red line in the pointed socket",
  [orient(stroke([(470, 640), (420, 604), (340, 578), (256, 546), (180, 514), (134, 486)],
                 [0, 12, 15, 13, 9, 0], n=13))], SRC_O)
P("eye", "socket", "gou_wen_bai_wen", "right", "white", "眼窝白纹", "white scroll under the eye",
  [orient(stroke([(438, 690), (400, 700), (352, 708), (300, 700), (252, 694), (214, 672)],
                 [0, 9, 11, 10, 8, 0], n=13)),
   orient(stroke([(452, 604), (400, 590), (320, 568), (240, 540), (176, 514), (136, 492)],
                 [0, 11, 13, 11, 8, 0], n=13))], SRC_O + " (white and red, [SGJ])")
P("eye", "socket", "gou_wen_hong_xian", "right", "accent", "眼窝红点", "red drops in the socket",
  [orient(ellipse(404, 670, 10, 13, rot=20)), orient(ellipse(168, 640, 9, 14, rot=-25))], SRC_O)

# ------------------------------------------------------------------ 三块瓦 brows and their ornament
P("brow", "brow", "zhi_mei", "right", "black", "直眉", "straight brow",
  [stroke([(464, 556), (404, 512), (310, 452), (214, 396), (150, 356)], [40, 48, 42, 28, 0],
          caps=("round", "point"))], SRC_B + " [QJF]; upright [PN4]")
# 云形眉 (典韦): the black body as before; inside it a red core and white cloud-eyes
P("brow", "brow", "yun_mei_hong_xin", "right", "accent", "云眉红芯", "red core of the cloud brow",
  [orient(stroke([(464, 566), (430, 538), (380, 510), (320, 484), (262, 462), (214, 440)],
                 [0, 14, 16, 14, 10, 0], n=13))], SRC_O)
P("brow", "brow", "yun_mei_bai_dian", "right", "white", "云眉白点", "white eyes of the cloud brow",
  [orient(ellipse(392, 492, 9, 8)), orient(ellipse(300, 464, 9, 8)), orient(ellipse(230, 440, 8, 7))],
  SRC_O)
# 火焰眉 (窦尔敦): a red flame core and yellow tongues inside the black flames
P("brow", "brow", "huo_yan_mei_hong_xin", "right", "accent", "火焰眉红芯", "red core of the flame brow",
  [orient(stroke([(468, 566), (420, 534), (360, 510), (290, 484), (226, 458), (170, 420)],
                 [0, 16, 18, 15, 11, 0], n=13))], SRC_O)
P("brow", "brow", "huo_yan_mei_huang_yan", "right", "accent2", "火焰眉黄焰", "yellow tongues of the flame brow",
  [orient(stroke([(404, 520), (402, 492), (408, 468)], [12, 8, 0], n=7, caps=("round", "point"))),
   orient(stroke([(332, 492), (328, 462), (330, 432)], [12, 8, 0], n=7, caps=("round", "point"))),
   orient(stroke([(262, 470), (250, 436), (246, 400)], [12, 8, 0], n=7, caps=("round", "point"))),
   orient(stroke([(200, 446), (180, 418), (164, 390)], [10, 7, 0], n=7, caps=("round", "point")))],
  SRC_O)

# ------------------------------------------------------------------ nose-socket ornament
P("nose", "nose", "jian_bi_wo_bai_xin", "centre", "white", "尖鼻窝白芯", "white centre of the pointed nose socket",
  both(stroke([(458, 760), (446, 800), (420, 830), (414, 862), (430, 884)], [0, 8, 10, 8, 0], n=11)),
  SRC_O)
P("nose", "nose", "hua_bi_wo_bai_xin", "centre", "white", "花鼻窝白芯", "white centre of the ornamented nose socket",
  both(stroke([(418, 826), (412, 856), (426, 884), (452, 890)], [0, 9, 8, 0], n=9)) +
  both(ellipse(456, 800, 6, 8)), SRC_O)
P("nose", "nose", "hua_bi_wo_hong_xin", "centre", "accent", "花鼻窝红点", "red drop of the ornamented nose socket",
  both(ellipse(432, 850, 7, 9, rot=-20)), SRC_O)


# ------------------------------------------------------------------ the weapons, in the 印堂
def halberds():
    """双戟 standing in the 印堂: two halberds splayed in a V from the 印堂 pillar.

    Each has a leaf spear point, a crescent blade (月牙) on the outer side and a cross-guard.
    """
    out = []
    for sgn in (-1, 1):
        a = np.array([500 + sgn * 12, 516.0])          # butt, in the 印堂
        b = np.array([500 - sgn * 58, 250.0])          # top of the shaft
        d = (b - a) / np.hypot(*(b - a))
        nrm = np.array([-d[1], d[0]])
        if np.dot(nrm, [-sgn, 0]) < 0:
            nrm = -nrm
        Q = lambda t, o=0.0: tuple(b + d * t + nrm * o)  # noqa: E731
        out.append(orient(stroke([tuple(a), tuple(a + (b - a) * 0.5), Q(0)], [10, 16, 15],
                                 n=9, caps=("round", "round"))))
        out.append(orient(smooth([Q(84), Q(42, 17), Q(10, 12), Q(-4), Q(10, -12), Q(42, -17)],
                                 corners=[0])))
        out.append(orient(smooth([Q(-10, 8), Q(6, 36), Q(28, 64), Q(4, 54), Q(-30, 42),
                                  Q(-64, 56), Q(-42, 30), Q(-30, 8)], corners=[2, 5])))
        out.append(orient(stroke([Q(-56, -20), Q(-56, 0), Q(-56, 20)], [7, 12, 7], n=5,
                                 caps=("round", "round"))))
    return out


P("forehead", "forehead", "shuang_ji", "centre", "black", "双戟", "paired halberds (典韦)",
  halberds(), SRC_F + " 典韦 [SGJ][DYJ][JUKE]; standing in the 印堂")


def hooks():
    """护手双钩 back to back in the 印堂, blades up, crooks curling outward, a crescent guard."""
    out = []
    for sgn in (-1, 1):
        X = lambda dx: 500 + sgn * dx  # noqa: E731
        blade = [(X(10), 556), (X(14), 500), (X(20), 420), (X(26), 346), (X(34), 290),
                 (X(50), 252), (X(76), 234), (X(102), 242), (X(118), 268), (X(116), 300),
                 (X(100), 316)]
        out.append(orient(stroke(blade, [0, 20, 22, 21, 19, 18, 17, 15, 13, 10, 0], n=19)))
        out.append(orient(stroke([(X(38), 314), (X(58), 328), (X(72), 358)], [16, 11, 0], n=7,
                                 caps=("round", "point"))))
        out.append(orient(stroke([(X(-6), 458), (X(6), 486), (X(26), 498), (X(50), 486),
                                  (X(66), 454)], [0, 12, 16, 12, 0], n=11)))
    return out


P("forehead", "forehead", "shuang_gou", "centre", "accent", "双钩", "paired hooks (窦尔敦)",
  hooks(), SRC_F + " 窦尔敦 [PN5][56TV]; standing in the 印堂")

# ------------------------------------------------------------------ eyes: one per kind of face
# (the eye is painted over the socket, so a socket drawn a few units outside the eye white
# reads as the eye's outline: 司马懿's round eye, 关羽's phoenix eye, 曹操's three-corner eye)
SRC_E = "Eye shapes after classic-makeups.md §3; drawn for lianpu"
DA = [(442, 630), (406, 596), (356, 584), (302, 590), (262, 616), (302, 650), (356, 662),
      (408, 652)]
P("eye", "eyeball", "yan_qiu_da", "right", "eye_white", "大眼白", "large eye white",
  [orient(smooth(DA, corners=[0, 4]))], SRC_E + " (三块瓦: large eyes [PN4])")
YUAN = arc_pts(356, 624, 60, 0, 360, 13)[:-1]
YUAN = [(x, 624 + (y - 624) * 0.62) for (x, y) in YUAN]
P("eye", "eyeball", "yan_qiu_yuan", "right", "eye_white", "圆眼白", "round eye white",
  [orient(smooth(YUAN))], SRC_E + " 圆眼 [QZ] 司马懿")
SANJ_E = [(436, 632), (402, 610), (350, 600), (298, 594), (248, 574), (286, 618), (348, 640),
          (404, 644)]
P("eye", "eyeball", "yan_qiu_san_jiao", "right", "eye_white", "三角眼白", "three-corner eye white",
  [orient(smooth(SANJ_E, corners=[0, 4]))], SRC_E + " 三角眼 [PN3] 曹操: the tail swept up")
FENG_E = [(438, 630), (402, 612), (350, 604), (296, 598), (244, 572), (290, 614), (350, 630),
          (406, 638)]
P("eye", "eyeball", "yan_qiu_feng", "right", "eye_white", "丹凤眼白", "phoenix eye white",
  [orient(smooth(FENG_E, corners=[0, 4]))], SRC_E + " 丹凤眼 [HXSK][JJBK] 关羽")
P("eye", "pupil", "tong_kong_da", "right", "pupil", "大瞳仁", "large pupil",
  [orient(ellipse(354, 623, 25, 25))], "anatomy")

dil = gen.dilate
P("eye", "socket", "yuan_yan_xian", "right", "black", "圆眼线", "round eye outline (with age lines)",
  [orient(smooth(dil(YUAN, 8)))] +
  [orient(stroke([(300, 640), (262, 656), (226, 664)], [0, 9, 0], n=7)),
   orient(stroke([(300, 612), (258, 600), (222, 590)], [0, 9, 0], n=7))],
  SRC_S + " 圆眼 [QZ][QJF] 司马懿: a line, not a filled socket; age lines [I]")
P("eye", "socket", "san_jiao_yan", "right", "black", "三角眼", "three-corner eye outline",
  [orient(smooth(dil(SANJ_E, 8), corners=[0, 4]))] +
  [orient(stroke([(262, 584), (214, 562), (168, 548)], [0, 10, 0], n=7)),
   orient(stroke([(266, 600), (216, 596), (166, 594)], [0, 9, 0], n=7)),
   orient(stroke([(276, 616), (230, 628), (184, 640)], [0, 8, 0], n=7))],
  SRC_S + " [PN3][QZ] 曹操: upswept tail, lines fanning from it")
P("eye", "socket", "dan_feng_yan", "right", "black", "丹凤眼", "phoenix eye outline",
  [orient(smooth([(444, 636), (404, 600), (350, 590), (294, 586), (240, 562), (196, 530),
                  (226, 574), (264, 604), (292, 622), (350, 638), (408, 646)],
                 corners=[0, 5]))],
  SRC_S + " [HXSK][JJBK] 关羽: long lines, the tail swept to the temple")
KIDNEY = [(462, 598), (480, 656), (460, 718), (398, 756), (312, 762), (238, 736), (196, 684),
          (190, 614), (212, 562), (256, 548), (292, 590), (340, 612), (394, 594), (434, 584)]
P("eye", "socket", "yao_zi_yan_wo", "right", "black", "腰子眼窝", "kidney socket",
  [orient(smooth(KIDNEY, corners=[10]))],
  SRC_S + " [CRI1] 僧脸: a bean, the concave edge toward the brow")

# ------------------------------------------------------------------ brows of the white faces
P("brow", "brow", "liu_ye_mei", "right", "black", "柳叶眉", "willow-leaf brow",
  [stroke([(458, 536), (412, 500), (352, 470), (292, 450), (236, 440)], [0, 20, 24, 16, 0])],
  SRC_B + " [ECB][DYJ] 曹操: rising from the head to the tail")
P("brow", "brow", "xi_zhi_mei", "right", "black", "细直眉", "thin level brow",
  [stroke([(460, 546), (410, 530), (340, 516), (270, 512), (214, 522)], [18, 26, 24, 16, 0],
          caps=("round", "point"))],
  SRC_B + " 司馬懿 [I] (classic-makeups.md §4: lower and straighter than 曹操's)")
P("brow", "brow", "wo_can_mei", "right", "black", "卧蚕眉", "sleeping-silkworm brow",
  [stroke([(468, 552), (424, 516), (356, 490), (286, 482), (232, 466), (200, 432)],
          [46, 66, 74, 66, 52, 34], caps=("round", "round"))], SRC_B + " [FDK] 关羽: plump, tail lifted")
P("brow", "brow", "tang_lang_mei", "right", "black", "螳螂眉", "mantis brow",
  [stroke([(472, 552), (404, 504), (324, 464), (254, 432), (204, 420), (174, 446), (180, 500)],
          [34, 42, 38, 30, 26, 22, 0], n=15, caps=("round", "point"))],
  SRC_B + " [JUDUO] 鲁智深 (shape [I]: a mantis foreleg)")
# 包拯's knitted ladle brows: the bowl at the inner end tilted up toward the crescent, the
# handle sweeping out and slightly down; black wrinkle knots in each bowl
P("brow", "brow", "shao_zi_mei", "right", "white", "勺子眉", "ladle brow (包拯, knitted)",
  [orient(ellipse(426, 462, 46, 58, rot=-30)),
   orient(stroke([(440, 488), (380, 484), (310, 490), (246, 500), (192, 514)], [70, 66, 58, 44, 0],
                 n=13, caps=("round", "point")))],
  "classic-makeups.md §4 包拯 [PN2][NANTO][KATO]")
P("brow", "brow", "shao_zi_mei_wen", "right", "black", "勺子眉皱纹", "wrinkle knots in the ladle brow",
  [orient(stroke([(452, 428), (430, 450), (418, 482)], [0, 12, 0], n=7)),
   orient(stroke([(430, 416), (406, 442), (394, 476)], [0, 11, 0], n=7)),
   orient(stroke([(468, 450), (450, 470), (442, 500)], [0, 11, 0], n=7))],
  "classic-makeups.md §4 包拯 [KATO]: wrinkled brow-knots")

# ------------------------------------------------------------------ 黄盖: 六分脸
# the white above the brows is two enlarged white brows either side of the red 通天 strip;
# the field draws them, the brow ground repeats their lower edge so that it moves with the brows
LIU_W = [(468, 24), (470, 160), (472, 300), (476, 420), (478, 470), (440, 482), (380, 490),
         (306, 504), (236, 528), (180, 562)] + [E(y, -1.5) for y in range(610, 190, -35)] + [(176, 150), (250, 80), (350, 38), (430, 24)]
P("field", "field", "liu_fen_lian", "centre", "white", "六分脸", "six-tenths face (white brows)",
  [orient(smooth(LIU_W, corners=[0, 4, 10, 22])), orient(mirror(smooth(LIU_W, corners=[0, 4, 10, 22])))],
  "Layout after 翁偶虹《脸谱概谈》 via classic-makeups.md §1 and §4 黄盖 [PN10][T45][TWT]; drawn for lianpu")
P("ground", "brow_ground", "lao_mei_di", "right", "white", "老眉白底", "old drooping brow ground",
  [orient(smooth([(476, 440), (478, 480), (446, 500), (382, 510), (306, 524), (234, 550),
                  (176, 590), E(650, -1.5), E(610, -1.5), E(570, -1.5), E(530, -1.5), E(490, -1.5), (170, 470), (250, 440),
                  (350, 432), (430, 430)], corners=[0, 7, 11]))],
  "Layout after classic-makeups.md §4 黄盖 [PN10][T45]; the tail runs to the face edge")

# ------------------------------------------------------------------ 鲁智深
P("forehead", "forehead", "she_li_zhu", "centre", "accent", "舍利珠", "relic bead",
  [orient(ellipse(500, 396, 46, 46))], SRC_F + " [CRI1] 僧脸")

# ------------------------------------------------------------------ 孙悟空
PEACH = [(500, 470), (462, 404), (392, 352), (302, 346), (222, 386), (170, 460), (150, 560),
         (164, 680), (210, 790), (286, 878), (376, 932), (448, 956), (500, 966)]
SRC_M = "classic-makeups.md §4 孙悟空 [T45][PIX][CRIMK]"
P("field", "field", "hou_lian", "centre", "main", "猴脸倒栽桃", "monkey face inverted peach",
  [gen.symsmooth(PEACH, corners_half=[0, 12])], SRC_M)
P("field", "field", "hou_lian_mo", "centre", "black", "猴脸墨边", "black edge of the peach",
  [gen.symsmooth(dil(PEACH, -10)[:1] + dil(PEACH, 10)[1:-1] + [(500, 980)], corners_half=[0, 12])],
  SRC_M + ": shapes outlined in black [I]")
P("field", "field", "hou_lian_jin", "centre", "accent", "猴脸金圈", "gold surround of the peach",
  [gen.symsmooth([(500, 440)] + dil(PEACH, 34)[1:-1] + [(500, 1010)], corners_half=[0, 12])],
  SRC_M + ": red and gold last [CRIMK]")
CLOUD = [(380, 300), (364, 262), (384, 228), (424, 224), (436, 186), (478, 166), (522, 174),
         (548, 204), (590, 200), (624, 226), (626, 266), (600, 294), (560, 300), (640, 316),
         (560, 330), (470, 326)]
P("forehead", "forehead", "jin_dou_yun", "centre", "accent", "筋斗云", "somersault cloud (孙悟空)",
  [orient(smooth(CLOUD, corners=[0, 3, 8, 13]))], SRC_F + " [TCMB]")


def curl(cx, cy, r, turns=1.3, sgn=1, w=8.0):
    """A scroll (卷云): a tapered spiral stroke of about ``turns`` turns, width up to ``w``."""
    pts = [(cx + sgn * r * (1 - t / (turns * 2 * math.pi)) * math.cos(t + math.pi / 2 * sgn),
            cy - r * (1 - t / (turns * 2 * math.pi)) * math.sin(t + math.pi / 2 * sgn))
           for t in np.linspace(0, turns * 2 * math.pi * 0.8, 9)]
    return orient(stroke(pts, [w * k for k in (0, .9, 1, 1, .9, .75, .6, .5, 0)], n=17))


P("forehead", "forehead", "jin_dou_yun_wen", "centre", "black", "筋斗云纹", "scroll lines of the cloud",
  [curl(406, 262, 26), curl(482, 214, 32), curl(586, 246, 26, sgn=-1),
   orient(stroke([(420, 306), (500, 312), (580, 310), (620, 318)], [0, 7, 6, 0], n=9))],
  SRC_F + " [TCMB]")
P("nose", "nose", "fan_bi_kong", "centre", "black", "翻鼻孔", "up-turned nostrils (猴)",
  both(ellipse(472, 840, 17, 14, rot=-20)) +
  both(stroke([(458, 846), (444, 820), (446, 790), (462, 770)], [24, 16, 9, 0], n=9,
              caps=("round", "point"))),
  "classic-makeups.md §4 孙悟空 [T45]: commas opening upward")
P("mouth", "mouth_corner", "jian_zui", "right", "black", "尖嘴", "pointed mouth (猴)",
  [stroke([(470, 962), (436, 976), (424, 1000), (440, 1024), (466, 1046), (494, 1060)],
          [0, 14, 18, 16, 14, 0], n=13)],
  "classic-makeups.md §4 孙悟空 [T45]: a beak closing to a point below the mouth")
P("mouth", "mouth_corner", "jian_zui_hong", "right", "main", "尖嘴红唇", "red beak of the pointed mouth",
  [orient(smooth([(500, 980), (456, 982), (432, 998), (450, 1022), (476, 1042), (500, 1054)],
                 corners=[0, 5]))], "classic-makeups.md §4 孙悟空 [I]: a short red-and-black beak")

# ------------------------------------------------------------------ 项羽
GANG = [(500, 176), (490, 236), (486, 316), (478, 338), (450, 324), (424, 284), (400, 218),
        (392, 290), (410, 344), (444, 378), (474, 394), (482, 426), (462, 446), (440, 458),
        (466, 520), (482, 580), (492, 636), (500, 690)]
P("field", "field", "gang_cha_lian", "centre", "main", "钢叉脸", "trident cross face (项羽)",
  [gen.symsmooth(GANG, corners_half=[0, 3, 6, 13, 17])],
  "classic-makeups.md §4 项羽 [XQ2]; shapes drawn for lianpu")
KU = [(462, 590), (468, 634), (444, 668), (390, 694), (330, 720), (272, 750), (222, 796),
      (224, 748), (178, 760), (194, 700), (240, 636), (302, 598), (378, 574), (436, 570)]
P("eye", "socket", "ku_sang_yan_wo", "right", "black", "哭丧眼窝", "weeping socket (down-slanting fish)",
  [orient(smooth(KU, corners=[6, 7, 8]))], SRC_S + " [XBH][XQ2] 项羽")

# ------------------------------------------------------------------ 程咬金: 碎花 (broken ornament)
P("cheek", "cheek", "sui_hua_wen", "right", "black", "碎花腮纹", "broken-flower cheek scrolls",
  [curl(300, 820, 38, w=14), curl(246, 918, 30, sgn=-1, w=12),
   orient(stroke([(352, 846), (372, 900), (362, 960)], [0, 14, 0], n=7)),
   orient(ellipse(222, 820, 11, 11)), orient(ellipse(372, 790, 10, 10))],
  "classic-makeups.md §1 碎花脸 [PN12][HOW] and §4 程咬金 [I]: small motifs under 0.15 face units")
P("forehead", "forehead", "sui_hua_e", "centre", "black", "碎花脑门", "broken-flower forehead scrolls",
  [curl(450, 300, 38, w=14), curl(550, 300, 38, sgn=-1, w=14),
   orient(stroke([(500, 226), (500, 270), (500, 350), (500, 420)], [0, 16, 18, 0], n=9)),
   orient(ellipse(500, 200, 12, 12)), orient(ellipse(418, 392, 11, 11)),
   orient(ellipse(582, 392, 11, 11))],
  "classic-makeups.md §1 碎花脸 [PN12][HOW] and §4 程咬金 [I]: no weapon, no taiji")

# ------------------------------------------------------------------ 项羽's 寿 brows
def shou_brow():
    """寿字眉: an upright 寿 glyph tilted up toward the temple along the brow line.

    三横, the stem and the 寸 below, with a rounded root at the 印堂 and a pointed flick at
    the temple.
    """
    cx, cy, s, w, rot = 326.0, 470.0, 176.0, 23.0, math.radians(-27)
    c, sn = math.cos(rot), math.sin(rot)

    def T(x, y):
        return (cx + s * (c * x - sn * y), cy + s * (sn * x + c * y))

    bars = [(-0.30, -0.44, 0.30, -0.44), (-0.40, -0.26, 0.40, -0.26), (-0.56, -0.06, 0.56, -0.06),
            (0.00, -0.62, 0.00, 0.06), (-0.44, 0.16, 0.50, 0.16), (0.26, 0.00, 0.26, 0.56),
            (0.26, 0.56, 0.08, 0.48), (-0.30, 0.32, -0.12, 0.46), (-0.46, 0.06, -0.26, 0.26)]
    out = []
    for (x0, y0, x1, y1) in bars:
        a, b = np.array(T(x0, y0)), np.array(T(x1, y1))
        t = (b - a) / np.hypot(*(b - a))
        a, b = a - t * w / 2, b + t * w / 2
        n = np.array([-t[1], t[0]]) * w / 2
        out.append(orient(gen.polygon([a + n, b + n, b - n, a - n])))
    # root at the 印堂 and flick to the temple, both along the glyph's long bar
    out.append(orient(stroke([(448, 552), (434, 540), T(0.62, -0.06)], [30, 26, 22], n=7,
                             caps=("round", "round"))))
    out.append(orient(stroke([T(-0.56, -0.06), (208, 420), (168, 392)], [22, 16, 0], n=7,
                             caps=("round", "point"))))
    return out


P("brow", "brow", "shou_zi_mei", "right", "black", "寿字眉", "longevity-glyph brow",
  shou_brow(), SRC_B + " [XQ2] 项羽: a deformed 寿 on a white ground")
P("ground", "brow_ground", "shou_mei_di", "right", "white", "寿字眉白底", "longevity brow ground",
  [orient(smooth([(476, 590), (470, 520), (420, 450), (340, 392), (250, 356), (176, 356),
                  (146, 392), (170, 452), (226, 512), (296, 570), (380, 608), (446, 618)]))],
  "classic-makeups.md §4 项羽 [XQ2]")

# ------------------------------------------------------------------ 司马懿's own lines
P("forehead", "forehead", "e_wen", "centre", "black", "额纹", "forehead age lines (司马懿)",
  [orient(stroke(arc_pts(500, 560 + 60 * k, 150 - 14 * k, 236, 304, 9), [0, 7, 8, 9, 9, 9, 8, 7, 0],
                 n=13)) for k in (-2, -1, 0)] +
  [orient(stroke([(486, 520), (482, 486), (486, 452)], [0, 7, 0], n=7)),
   orient(stroke([(514, 520), (518, 486), (514, 452)], [0, 7, 0], n=7))],
  SRC_F + " 司马懿 [I]: age lines across the forehead (not 曹操's fan of 印堂 lines)")

if __name__ == "__main__":
    print(gen.write_all(), "patterns written")
