"""Issue 16: each classic makeup names the description it follows and the marks that
identify the character, each mark is drawn, and no two makeups share both brows and sockets."""

import itertools
import shutil

import pytest

from lianpu import PatternBank
from lianpu._util.toml import read_toml
from lianpu.errors import PatternError
from paths import TESTS

DATA = TESTS / "data" / "bank"


@pytest.fixture(scope="module")
def real():
    return PatternBank()


def _keys(makeup, class_):
    return frozenset(layer.pattern.key for layer in makeup.layers
                     if layer.pattern.class_ == class_)


def test_every_makeup_follows_a_description_and_lists_drawn_marks(real):
    makeups = real.makeups()
    assert len(makeups) == 20
    for m in makeups:
        doc = read_toml(m.file)
        assert isinstance(doc.get("follows"), str) and doc["follows"].strip(), m.id
        marks = doc.get("marks")
        assert isinstance(marks, dict) and len(marks) >= 3, m.id
        drawn = {layer.pattern.key for layer in m.layers}
        assert set(marks.values()) <= drawn, m.id  # the loader checks it too


def test_no_two_makeups_share_brows_and_sockets(real):
    for a, b in itertools.combinations(real.makeups(), 2):
        same = _keys(a, "brow") == _keys(b, "brow") and _keys(a, "socket") == _keys(b, "socket")
        assert not same, (a.id, b.id)


@pytest.mark.parametrize(
    ("marks", "fragment"),
    [('[marks]\n"x" = "brow/brow/not_a_layer"\n', "marks.x"),
     ('marks = ["brow/brow/test_brow"]\n', "marks: expected a table"),
     ('[marks]\n"x" = 3\n', "marks.x")],
)
def test_a_mark_must_be_drawn(tmp_path, marks, fragment):
    dst = tmp_path / "bank"
    shutil.copytree(DATA, dst)
    path = dst / "makeups" / "test_face.toml"
    text = path.read_text(encoding="utf-8")
    head, sep, rest = text.partition("[colours]")
    path.write_text(head + marks + "\n" + sep + rest, encoding="utf-8")
    with pytest.raises(PatternError, match=fragment):
        PatternBank(dst, bundled=False).makeup("test_face")
