"""Expressions: intensities, refusal of out-of-range values, arithmetic, presets, parsing."""

import math

import numpy as np
import pytest

from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, parse_expression, preset, presets
from lianpu.errors import AUBankError, InputError


@pytest.fixture(scope="module")
def bank():
    return AUBank()


def test_intensities_and_effective():
    e = Expression({"AU12R": 0.8}, 0.5, AU6R=0.4, AU4L=0.0)
    assert e.intensities == {"AU12R": 0.8, "AU6R": 0.4}
    assert e.intensity == 0.5
    assert e.effective == {"AU12R": 0.4, "AU6R": 0.2}
    np.testing.assert_array_equal(e.vector(["AU6R", "AU12R", "AU1R"]), [0.2, 0.4, 0.0])


@pytest.mark.parametrize("value", [1.5, -0.1, math.nan, math.inf, "0.5", True])
def test_out_of_range_is_refused(value):
    with pytest.raises(InputError, match="AU12R: expected a number in"):
        Expression({"AU12R": value})
    with pytest.raises(InputError, match="intensity: expected a number in"):
        Expression({}, value)


def test_bad_names_are_refused():
    with pytest.raises(InputError, match="expected AU names"):
        Expression({"smile": 1.0})
    with pytest.raises(AUBankError, match="'AU99R' is not in the AU bank"):
        Expression({"AU99R": 1.0}).vector(["AU1R"])


def test_sum_scale_interpolate():
    a = Expression({"AU12R": 0.5}, 0.8)
    b = Expression({"AU12R": 0.2, "AU6R": 1.0})
    s = a + b
    assert s.intensity == 1.0
    assert s.intensities == pytest.approx({"AU12R": 0.6, "AU6R": 1.0})
    assert (2 * a).intensities == {"AU12R": 1.0} and (2 * a).intensity == 0.8
    with pytest.raises(InputError, match="AU6R: the sum is 2, above 1"):
        b + b  # noqa: B018
    half = a.interpolate(b, 0.5)
    assert half.intensities == pytest.approx({"AU12R": 0.3, "AU6R": 0.5})
    assert a.interpolate(b, 0.0).effective == pytest.approx(a.effective)
    with pytest.raises(InputError):
        a.interpolate(b, 1.5)
    assert a.at(0.3).intensities == a.intensities and a.at(0.3).intensity == 0.3
    with pytest.raises(InputError):
        -1 * a  # noqa: B018


def test_presets(bank):
    table = presets(bank)
    assert list(table)[:4] == ["neutral", "happy", "sad", "angry"]
    assert {"surprise", "fear", "disgust", "contempt"} <= set(table)
    assert table["neutral"].intensities == {}
    sad = table["sad"].intensities
    for au in ("AU1R", "AU1L", "AU4R", "AU4L", "AU15R", "AU15L"):
        assert sad[au] > 0
    contempt = table["contempt"].intensities
    assert set(contempt) == {"AU12R", "AU14R"}  # unilateral
    for e in table.values():
        e.vector(bank.names)  # every AU exists
    with pytest.raises(AUBankError, match="preset 'grin'"):
        preset("grin", bank)


def test_parse(bank):
    e = parse_expression("sad, AU26=0.3", bank, 0.6)
    assert e.intensity == 0.6
    assert e.intensities["AU26"] == 0.3 and e.intensities["AU1L"] == 1.0
    assert parse_expression("AU12=0.5", bank).intensities == {"AU12R": 0.5, "AU12L": 0.5}
    assert parse_expression("AU12R=0.8 AU6L", bank).intensities == {"AU12R": 0.8, "AU6L": 1.0}
    assert parse_expression("happy=0.5", bank) == 0.5 * preset("happy", bank).at(1.0)
    with pytest.raises(InputError, match="expected a preset"):
        parse_expression("grin", bank)
    with pytest.raises(InputError, match="AU12R: expected a number in"):
        parse_expression("AU12R=60", bank)
    with pytest.raises(AUBankError, match="AU99"):
        parse_expression("AU99=0.5", bank)
