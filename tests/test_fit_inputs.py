"""``--free`` bounds and the fit's "on its bound" note, without solving."""

from __future__ import annotations

import pytest

from golfpin.anthropometry import GolferSpec
from golfpin.club import ClubSpec
from golfpin.design import FIELDS
from golfpin.errors import SpecError
from golfpin.fit import TOLERANCE, on_bound, parse_free

G, C = GolferSpec(), ClubSpec()


@pytest.mark.parametrize("name", ["club.length", "club.head_mass", "club.modulus_scale"])
def test_free_without_bounds_takes_the_fields_allowed_range(name):
    """An open lower end is moved just inside (to an allowed value of the field); a
    closed range (golfer.mass) is taken as it is."""
    f = FIELDS[name]
    assert f.lower_open
    bounds = parse_free([name, "golfer.mass"], G, C)
    lo, hi = bounds[name]
    assert hi == f.upper
    assert f.lower < lo < f.lower + 1e-6 * (f.upper - f.lower)
    ClubSpec(**{name.split(".")[1]: lo})
    mass = FIELDS["golfer.mass"]
    assert bounds["golfer.mass"] == (mass.lower, mass.upper)


@pytest.mark.parametrize("item", ["club.loft=", "club.length="])
def test_free_with_an_empty_range_after_the_equals_sign_is_refused(item):
    with pytest.raises(SpecError) as err:
        parse_free([item], G, C)
    message = str(err.value)
    name = item.split("=")[0]
    assert message.startswith(f"--free {name} = ") and "\n" not in message
    assert "is not allowed: must be LO:HI, two numbers" in message


def test_a_fitted_value_within_the_fits_tolerance_of_a_bound_is_on_it():
    """Ipopt leaves a value on a bound a little inside it (FI34: 6.0000000176 of
    [6, 16], 1.8e-9 of the width); the fit resolves the fields to TOLERANCE of it."""
    lo, hi = 6.0, 16.0
    width = hi - lo
    assert on_bound(6.0000000176, lo, hi) == "lower"
    assert on_bound(lo, lo, hi) == "lower"
    assert on_bound(hi - 0.5 * TOLERANCE * width, lo, hi) == "upper"
    assert on_bound(lo + 2.0 * TOLERANCE * width, lo, hi) is None
    assert on_bound(hi - 2.0 * TOLERANCE * width, lo, hi) is None
    assert on_bound(9.8, lo, hi) is None
