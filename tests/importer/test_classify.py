"""Classes by label (English, Chinese, longest name first) and by position."""

import pytest

import lianpu
from lianpu.importer.classify import label_class, position_class, side_of

LATTICES = lianpu.AUBank().lattices
BANK = lianpu.PatternBank()


@pytest.mark.parametrize(("label", "ident", "cls"), [
    ("Layer 1/brows", "path12", "brow"),
    ("眉", "", "brow"),
    ("eyes/眼窝", "", "socket"),
    ("Layer 2/眼白底 left", "", "eye_ground"),  # not 眼白, an eyeball
    ("faces/Eye-White", "", "eyeball"),
    ("mouth_corner", "", "mouth_corner"),
    ("nose and mouth", "nose", "nose"),  # the id first
    ("features", "use4/mouth", "interior"),  # a clone: the use's own id first
    ("印堂纹", "", "forehead"),
])
def test_labels_name_classes(label, ident, cls):
    assert label_class(label, ident)[0] == cls


def test_labels_without_a_class_name():
    assert label_class("Layer 1/path842", "path842") is None
    assert label_class("browser", "") is None  # whole words only
    assert label_class("cheekbone", "") is None


def test_bank_titles_mostly_name_their_class():
    # The bank's own titles ("卧蚕眉 sleeping-silkworm brow") as labels: most name a class.
    patterns = BANK.patterns()
    named = [(p, label_class(p.title)) for p in patterns]
    right = sum(r is not None and r[0] == p.class_ for p, r in named)
    wrong = sum(r is not None and r[0] != p.class_ for p, r in named)
    assert right >= 0.75 * len(patterns) and wrong <= 0.05 * len(patterns)


def test_side_of():
    assert side_of((100, 0, 500, 10)) == "right"
    assert side_of((500, 0, 700, 10)) == "left"
    assert side_of((499, 0, 501, 10)) == "across"


def test_every_bank_pattern_in_its_own_box_goes_to_a_class_whose_box_holds_it():
    for p in BANK.patterns(side="right")[::3]:
        cls, held = position_class(p.bounds, LATTICES)
        # Its own box holds it whole, so the class taken holds at least 95 % of it.
        assert held >= 0.95 and "right" in lianpu.bank.schema.CLASSES[cls].sides


def test_the_smallest_holding_box_wins_and_left_shapes_mirror():
    x0, y0, x1, y1 = LATTICES["pupil"].box
    inner = (x0 + 20, y0 + 20, x1 - 20, y1 - 20)
    assert position_class(inner, LATTICES)[0] == "pupil"
    mirrored = (1000 - inner[2], inner[1], 1000 - inner[0], inner[3])
    assert position_class(mirrored, LATTICES) == position_class(inner, LATTICES)
    # Dark shapes are not white grounds; across the midline only centre classes.
    cls, _ = position_class((450, 700, 550, 900), LATTICES, light=False)
    assert lianpu.bank.schema.CLASSES[cls].region != "ground"
    assert "centre" in lianpu.bank.schema.CLASSES[cls].sides


def test_no_pinyin_id_of_the_bank_reads_as_a_class_name():
    # Ids are read before labels, and the bank's (and many artists') ids are pinyin: no
    # English class name may be a pinyin syllable ("fang" was one: 方 in fang_jiao_...).
    assert [p.id for p in BANK.patterns() if label_class("", p.id) is not None] == []
