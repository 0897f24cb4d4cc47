"""The slivers of field colour that open inside the white grounds under an expression.

A pixel is a sliver when, at 512 px, (1) the field colour shows there in the deformed
makeup (the coverage of the colour field's patterns, times the coverage left by every layer
painted over them, is above 1/2), (2) it lay inside the white grounds' outline at neutral
and (3) it still lies inside their deformed outline as the colour field carries it: the
neutral grounds' outlines moved by the field's own motion (that of the field's drawn edges
near them; where it draws none, its colour is uniform there and the ground's motion is
taken). The grounds are painted over the
field, so no field colour can show inside the grounds' *own* deformed shapes; what opens a
sliver is the field's colour edge left behind where a ground moved off and the field did
not follow (the field still holds white there: its hole, or the ground it lay under). Where
the field moves as the ground does, (3) is the ground's own deformed outline and nothing
counts. Outlines are the regions the shapes enclose, holes filled (brows, sockets and eyes
sit in holes of some grounds). Counted as a fraction of the face's pixels (the skin's
coverage at neutral).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from lianpu.render.raster import layer_coverages, shape_coverage

GROUND_CLASSES = ("brow_ground", "eye_ground", "nose_ground")
SIZE = 512


def _groups(makeup):
    """Group ids of the field colour (non-white field patterns) and of the grounds."""
    field, grounds = set(), set()
    white = {makeup.layer_colour(i) for i, layer in enumerate(makeup.layers)
             if layer.pattern.class_ in GROUND_CLASSES}
    for i, layer in enumerate(makeup.layers):
        gid = makeup.layer_id(i)
        if layer.pattern.class_ in GROUND_CLASSES:
            grounds.add(gid)
        elif layer.pattern.class_ == "field" and makeup.layer_colour(i) not in white:
            field.add(gid)
    return field, grounds


def _masks(covs, field, grounds):
    """(field colour shown, grounds' filled outline, skin) of one image's coverages."""
    shown = None
    ground = None
    skin = None
    for gid, _, cov in covs:  # painting order
        cov = cov.astype(np.float64)
        if shown is not None:
            shown *= 1.0 - cov
        if gid in field:
            shown = cov if shown is None else shown + cov
        if gid in grounds:
            ground = cov if ground is None else np.maximum(ground, cov)
        if skin is None:
            skin = cov  # the face's skin is painted first
    shape = covs[0][2].shape
    shown = np.zeros(shape) if shown is None else shown
    outline = (ndimage.binary_fill_holes(ground > 0.5) if ground is not None
               else np.zeros(shape, bool))
    return shown > 0.5, outline, skin > 0.5


def _points(drawing, groups):
    lay = drawing.layout
    return [r for k, g in enumerate(lay.shape_groups) if lay.groups[int(g)].id in groups
            for r in drawing.rings(k)], [lay.fill_rules[k] for k, g in
                                         enumerate(lay.shape_groups)
                                         if lay.groups[int(g)].id in groups]


def _carried_outline(still, moved, field_points, grounds, size, reach=15.0):
    """The neutral grounds' filled outline carried by the colour field's own motion.

    The field's motion at a ground outline point: the inverse-distance mean of the
    displacements of the points of the field's drawn shapes (the rig's output) within
    ``reach`` canvas units. Where the field draws no edge that near, its colour is uniform
    around the ground and cannot open a sliver there: the point keeps the ground's motion.

    ``reach`` is 15 units (8 px at 512 px): an edge of the field that close runs along the
    ground's edge. It was 30, which let a drawn edge of the face 10 to 30 units off stand
    for the field's motion where the field's colour is uniform: under 程咬金's sad the
    brow grounds' top edge, moving down 5 to 7 units beneath a uniform green, took the
    hairline's 4 units and counted 0.068 % of the face (no gap shows there at 1024 px,
    the green's edge is the ground's). At 15 the coupled bank leaves at most 0.02 % in
    the cases the issue names, and the bank without coupling still opens 0.100 % (姜维
    angry) and 0.091 % (程咬金 surprise): the measure keeps its power
    (``test_slivers_open_without_the_coupling``).
    """
    p0 = np.concatenate(_points(still, field_points)[0])
    p1 = np.concatenate(_points(moved, field_points)[0])
    fills = []
    lay = still.layout
    for k, g in enumerate(lay.shape_groups):
        if lay.groups[int(g)].id not in grounds:
            continue
        carried = []
        for r0, r1 in zip(still.rings(k), moved.rings(k), strict=True):
            d = np.sqrt(((r0[:, None, :] - p0[None, :, :]) ** 2).sum(axis=2))
            w = np.where(d < reach, 1.0 / (d + 1.0) ** 2, 0.0)
            total = w.sum(axis=1)
            field_disp = (w @ (p1 - p0)) / np.where(total > 0, total, 1.0)[:, None]
            # fade from the field's motion to the ground's where the field's edges thin out
            mix = np.clip(total * (reach / 3 + 1.0) ** 2, 0.0, 1.0)[:, None]
            carried.append(r0 + mix * field_disp + (1 - mix) * (r1 - r0))
        fills.append((carried, lay.fill_rules[k]))
    return ndimage.binary_fill_holes(shape_coverage(fills, size) > 0.5)


def sliver_fraction(rig, expression, *, neutral=None, size: int = SIZE) -> float:
    """The slivers' share of the face's pixels (see the module notes), 0..1.

    ``rig`` is a :class:`lianpu.MakeupRig`; ``neutral`` optionally the coverages of its
    neutral drawing (``layer_coverages``), to reuse across expressions.
    """
    makeup = rig.makeup
    field, grounds = _groups(makeup)
    if not field or not grounds:
        return 0.0
    still = rig.drawing(rig.au_bank.preset("neutral"))
    n_covs = neutral if neutral is not None else layer_coverages(still, size)
    _, outline0, face = _masks(n_covs, field, grounds)
    moved = rig.drawing(expression)
    shown, _, _ = _masks(layer_coverages(moved, size), field, grounds)
    field_points = field | {g.id for g in still.layout.groups if not g.id.startswith("layer-")}
    carried = _carried_outline(still, moved, field_points, grounds, size)
    return float((shown & outline0 & carried).sum() / face.sum())


#: The eye's own classes: the white, and the lids and sockets whose edge it shares.
EYE_WHITE, EYE_EDGES = ("eyeball",), ("lid", "socket")
LID_SIZE = 1024


def _eye_masks(rig, expression, size):
    makeup = rig.makeup
    ids = {c: {makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
               if layer.pattern.class_ in c} for c in (EYE_WHITE, EYE_EDGES)}
    white = edge = None
    clear = None  # the share of each pixel the eye's layers (and the pupil) leave uncovered
    eye = set(ids[EYE_WHITE]) | set(ids[EYE_EDGES]) | {
        makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
        if layer.pattern.class_ == "pupil"}
    for gid, _, cov in layer_coverages(rig.drawing(expression), size):
        cov = cov.astype(np.float64)
        if gid in ids[EYE_WHITE]:
            white = cov if white is None else np.maximum(white, cov)
        if gid in ids[EYE_EDGES]:
            edge = cov if edge is None else np.maximum(edge, cov)
        if gid in eye:
            clear = 1.0 - cov if clear is None else clear * (1.0 - cov)
    return white, edge, clear


def lid_gap(rig, expression, *, size: int = LID_SIZE) -> float:
    """What shows between the eye white and its lids and sockets, beyond neutral, in px.

    The band is the pixels within 2 px of both the eye white and a lid or socket (coverage
    above 1/2); what shows there is the share of each pixel that none of the eye's layers
    (white, lids, sockets, pupil) covers, summed, px at ``size`` px wide. Where the white
    and its lid share their edge that is antialiasing alone at neutral (the two edges' half
    covered pixels let a little of the ground through); the result is the sum under the
    expression minus the sum at neutral, so a gap that opens between them counts by its
    area and an unchanged shared edge counts 0. 0.0 for a makeup without both.
    """
    white, edge, _ = _eye_masks(rig, rig.au_bank.preset("neutral"), size)
    if white is None or edge is None:
        return 0.0
    disk = np.hypot(*np.mgrid[-2:3, -2:3]) <= 2

    def shown(e) -> float:
        w, lid, clear = _eye_masks(rig, e, size)
        band = ndimage.binary_dilation(w > 0.5, disk) & ndimage.binary_dilation(lid > 0.5, disk)
        return float(clear[band].sum())

    return shown(expression) - shown(rig.au_bank.preset("neutral"))
