"""Every shipped file under cases/ is valid: case files load, sweep specs expand to valid cases
only, optimisation specs read (what a newcomer copies must work)."""

import tomllib

import pytest

from conftest import CASES
from tankfsi.case import load_case
from tankfsi.optimize.spec import read_optimize_spec
from tankfsi.sweeps import expand, read_spec

FILES = sorted(CASES.rglob("*.toml"))


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(CASES)))
def test_shipped_file_is_valid(path):
    raw = tomllib.loads(path.read_text())
    if path.parent.name == "sweeps":
        spec, base = read_spec(path)
        cases = expand(spec, base)
        assert cases and all(c.case_toml is not None for c in cases), [c.error for c in cases]
    elif path.parent.name == "optimize":
        read_optimize_spec(path)
    else:
        assert "base" not in raw
        load_case(path)


def test_every_kind_is_shipped():
    assert {p.parent.name for p in FILES} >= {"cases", "paper", "sweeps", "optimize"}
