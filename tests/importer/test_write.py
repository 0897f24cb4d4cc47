"""The bank folder: atomic, never replaced unasked, exactly what the bank reads."""

import numpy as np
import pytest

import lianpu
from editor_drawing import editor_drawing
from lianpu.bank.svgfile import parse_pattern_svg
from lianpu.bank.svgwrite import pattern_file_svg
from lianpu.errors import InputError
from lianpu.importer import build_import, write_import

BANK = lianpu.PatternBank()


def test_pattern_files_read_back_exactly():
    patterns = BANK.patterns()
    rigid = [p for p in patterns if p.motion == "rigid"]
    assert rigid  # the emblems' data-motion is written too
    for p in patterns[::5] + rigid:
        q = parse_pattern_svg(pattern_file_svg(p), stem=p.id)
        assert (q.key, q.side, q.role, q.title, q.source, q.motion) == (
            p.key, p.side, p.role, p.title, p.source, p.motion)
        for a, b in zip(p.subpaths, q.subpaths, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.fixture(scope="module")
def result():
    return build_import(editor_drawing(BANK.makeup("lu_zhishen")), "imp_lu")


def test_an_existing_folder_is_kept_unless_overwrite(result, tmp_path):
    out = write_import(result, tmp_path / "bank")
    before = sorted(p.relative_to(out) for p in out.rglob("*"))
    with pytest.raises(InputError, match="exists"):
        write_import(result, out, overwrite=False)
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before
    (out / "notes.txt").write_text("mine", encoding="utf-8")
    with pytest.raises(InputError, match="notes.txt, which an import does not write"):
        write_import(result, out, overwrite=True)
    assert (out / "notes.txt").read_text(encoding="utf-8") == "mine"
    (out / "notes.txt").unlink()
    write_import(result, out, overwrite=True)
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before
    assert [p.name for p in tmp_path.iterdir()] == ["bank"]  # no staging left behind


def test_the_folder_holds_the_patterns_the_makeup_and_custom_colours(tmp_path):
    d = editor_drawing(BANK.makeup("lu_zhishen"))
    blue = [lianpu.FilledShape(s.id, s.label, s.group,
                               "#3366ff" if s.group.startswith("layer-00") else s.fill, 1.0,
                               s.fill_rule, subpaths=s.subpaths) for s in d.shapes]
    recoloured = lianpu.Drawing.from_shapes(blue, groups=d.layout.groups)
    result = build_import(recoloured, "blue_face")
    out = write_import(result, tmp_path / "bank")
    assert (out / "palette.toml").is_file()
    folder = lianpu.PatternBank(out)
    assert folder.check().ok
    m = folder.makeup("blue_face")
    assert m.colours["main"] == "custom_3366ff" and m.hex("custom_3366ff") == "#3366ff"
    assert sorted(folder.keys()) == sorted(BANK.keys() + [p.key for p in result.patterns])
