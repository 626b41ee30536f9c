"""The documented-parameter check of tests/unit/test_docs.py, on the controller-bank modules."""

import pytest

from tests.unit.test_docs import _undocumented

MODULES = [
    "halfcar_mj.controllers.groundhook",
    "halfcar_mj.controllers.semi_active",
    "halfcar_mj.controllers.policy",
    "halfcar_mj.controllers.hinf",
    "halfcar_mj.controllers.preview",
    "halfcar_mj.controllers.mpc",
]


@pytest.mark.parametrize("module_name", MODULES)
def test_every_parameter_is_documented(module_name):
    pytest.importorskip(module_name)
    assert _undocumented(module_name) == []
