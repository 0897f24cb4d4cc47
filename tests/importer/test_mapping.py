"""map.toml: overrides of classes and the face, names and tolerances, read and applied."""

import pytest

import lianpu
from editor_drawing import editor_drawing
from lianpu.errors import InputError
from lianpu.importer import build_import
from lianpu.importer.mapping import read_mapping

BANK = lianpu.PatternBank()


def test_a_file_and_a_dict_read_the_same(tmp_path):
    text = ('name_zh = "试"\nname_en = "Trial"\npair_tolerance = 2\n'
            '[landmarks]\nchin = [1, 2]\nnose_tip = [3.5, 4]\n[classes]\n"a/b" = "skip"\n')
    (tmp_path / "map.toml").write_text(text, encoding="utf-8")
    from_file = read_mapping(tmp_path / "map.toml")
    assert from_file == read_mapping({"name_zh": "试", "name_en": "Trial", "pair_tolerance": 2,
                                      "landmarks": {"chin": [1, 2], "nose_tip": [3.5, 4]},
                                      "classes": {"a/b": "skip"}})
    assert from_file["landmarks"] == {"chin": (1.0, 2.0), "nose_tip": (3.5, 4.0)}
    assert read_mapping(None) == {}


def test_errors_name_the_file_and_field(tmp_path):
    (tmp_path / "map.toml").write_text('[classes]\npath3 = "eyebrow"\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"map.toml: classes.path3: expected a class"):
        read_mapping(tmp_path / "map.toml")
    with pytest.raises(InputError, match="mapping: expected a map.toml path or a dict"):
        read_mapping(3)


def test_overrides_names_and_tolerances_apply():
    original = BANK.makeup("guan_yu")
    d = editor_drawing(original)
    brow_r = next(s.id for s in d.shapes if "wo_can_mei" in s.group)
    result = build_import(d, "mapped", {
        "name_zh": "关公", "name_en": "Lord Guan", "face_type": "整脸",
        "pair_tolerance": 0.01, "classes": {brow_r: "cheek"}})
    m = result.makeup
    assert (m.name_zh, m.name_en, m.face_type) == ("关公", "Lord Guan", "整脸")
    row = next(a for a in result.assignments if a.id == brow_r)
    assert row.class_ == "cheek" and row.how == "map.toml"
    # The right brow is a cheek now, so the left one has no partner: one-sided patterns.
    brows = [p for p in result.patterns if p.class_ == "brow"]
    assert [p.side for p in brows] == ["left"]
    # A tolerance of 0.01 units still pairs the bank's exact mirror images.
    assert sum(p.mirror for p in result.pieces) == sum(la.mirror for la in original.layers) - 1
