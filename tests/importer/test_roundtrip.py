"""The central test: bank makeup -> editor drawing -> import -> bank folder -> same makeup."""

import numpy as np
import pytest

import lianpu
from editor_drawing import SCALE, editor_drawing
from lianpu.importer import build_import, import_drawing
from lianpu.render.raster import rasterize_makeup

BANK = lianpu.PatternBank()
SLOW = [m for m in BANK.makeup_ids() if m not in ("guan_yu",)]


def _same_makeup(original, imported):
    assert len(imported.layers) == len(original.layers)
    for i, (a, b) in enumerate(zip(original.layers, imported.layers, strict=True)):
        pa, pb = a.pattern, b.pattern
        assert pb.class_ == pa.class_, (i, pa.key)
        assert b.mirror == a.mirror, (i, pa.key)
        assert pb.side == pa.side, (i, pa.key)
        assert imported.layer_colour(i) == original.layer_colour(i), (i, pa.key)
        assert pb.motion == pa.motion, (i, pa.key)
        assert len(pb.shapes) == len(pa.shapes)
        for sa, sb in zip(pa.shapes, pb.shapes, strict=True):
            assert sb.fill_rule == sa.fill_rule
            for ca, cb in zip(sa.subpaths, sb.subpaths, strict=True):
                # Page units back to canvas units, on the placement's grid: exactly.
                np.testing.assert_array_equal(cb, ca)
    assert imported.skin == original.skin


def _rigid_shapes(makeup) -> dict[str, str]:
    """map.toml's [motion] for the makeup's rigid emblems: a drawing cannot say it itself."""
    rigid = {part.group.id for part in makeup.parts()
             if part.pattern is not None and part.pattern.motion == "rigid"}
    return {s.id: "rigid" for s in makeup.drawing().shapes if s.group in rigid}


def _roundtrip(tmp_path, name):
    original = BANK.makeup(name)
    result = import_drawing(editor_drawing(original), tmp_path / "out", id=f"imp_{name}",
                            mapping={"motion": _rigid_shapes(original)})
    folder = lianpu.PatternBank(tmp_path / "out")
    report = folder.check()
    assert report.ok, report.errors
    imported = folder.makeup(f"imp_{name}")
    _same_makeup(original, imported)
    return original, imported, result


def test_guan_yu_round_trip(tmp_path):
    original, imported, result = _roundtrip(tmp_path, "guan_yu")
    assert abs(result.placement.scale - 1 / SCALE) < 1e-12
    assert not result.custom_colours and not result.lattices.grown
    assert not (tmp_path / "out" / "au_bank").exists()
    # Neutral and angry renders agree: the same patterns on the same lattices.
    for expression in (None, "angry"):
        a, b = original, imported
        if expression:
            a, b = lianpu.express(a, expression), lianpu.express(b, expression)
        ra = np.asarray(rasterize_makeup(a, 128), dtype=int)
        rb = np.asarray(rasterize_makeup(b, 128), dtype=int)
        assert np.abs(ra - rb).max() <= 1


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_every_bank_makeup_round_trips(tmp_path, name):
    original, imported, _ = _roundtrip(tmp_path, name)
    a = np.asarray(rasterize_makeup(lianpu.express(original, "angry"), 96), dtype=int)
    b = np.asarray(rasterize_makeup(lianpu.express(imported, "angry"), 96), dtype=int)
    assert np.abs(a - b).max() <= 1


def test_unlabelled_shapes_go_by_position_and_keep_the_pairs():
    # Without labels the classes come from the lattice boxes; pairing and colours do not
    # depend on them.
    original = BANK.makeup("guan_yu")
    result = build_import(editor_drawing(original, labels=False), "imp_unlabelled")
    imported = result.makeup
    assert [layer.mirror for layer in imported.layers] == [la.mirror for la in original.layers]
    assert [imported.layer_colour(i) for i in range(len(imported.layers))] == [
        original.layer_colour(i) for i in range(len(original.layers))]
    rows = [a for a in result.assignments if a.class_ is not None]
    assert all(a.how.startswith("position") for a in rows)
    truth = [la.pattern.class_ for la in original.layers
             for _ in range(len(la.pattern.shapes) * (2 if la.mirror else 1))]
    assert len(rows) == len(truth)
    right = sum(a.class_ == t for a, t in zip(rows, truth, strict=True))
    assert right >= 0.85 * len(truth)  # the class boxes overlap; most still tell (16 of 18)
