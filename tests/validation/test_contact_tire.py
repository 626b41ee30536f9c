"""The contact tire's validation (``halfcar validate --contact``, checks 10) on every vehicle.

Static deflection within 2 % of m g / k_t, RMS body acceleration on an ISO 8608
class C road at 20 m/s within 5 % of the point-follower tire, and lift-off
over a step down as exactly zero contact force (never negative). About 5-15 s
per vehicle.
"""

from __future__ import annotations

import pytest

from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.validate import CONTACT_ISO_BOUND, CONTACT_STATIC_BOUND, contact_tire, validate


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", VEHICLES)
def test_contact_tire_checks_pass(vehicle):
    checks = contact_tire(default_params(vehicle))
    assert [c.number for c in checks] == [10, 10, 10]
    static, iso, liftoff = checks
    assert static.bound == CONTACT_STATIC_BOUND and static.passed, static
    assert iso.bound == CONTACT_ISO_BOUND and iso.passed, iso
    assert liftoff.passed and liftoff.error == 0.0 and "off the ground" in liftoff.detail, liftoff


@pytest.mark.slow
def test_validate_adds_checks_10_only_when_asked():
    p = default_params("quarter")
    plain = validate(p, time_domain=False)
    assert all(c.number < 10 for c in plain.checks)
    full = validate(p, time_domain=False, contact=True)
    assert [c.number for c in full.checks if c.number == 10] == [10, 10, 10] and full.ok
