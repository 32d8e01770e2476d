"""The API reference (docs/api.md) is generated from the docstrings, and every public name has one."""

import importlib.util
from pathlib import Path

import pytest

MAKE_API = Path(__file__).resolve().parent.parent / "docs" / "make_api.py"


@pytest.fixture(scope="module")
def make_api():
    spec = importlib.util.spec_from_file_location("make_api", MAKE_API)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_public_function_has_a_docstring(make_api):
    assert make_api.missing_docstrings() == []


def test_api_page_is_up_to_date(make_api):
    assert make_api.API_PAGE.read_text(encoding="utf-8") == make_api.render(), (
        "docs/api.md is stale: run python docs/make_api.py")


def test_the_page_lists_the_protocol_api(make_api):
    text = make_api.render()
    for name in ("run_protocol(motor", "class `TabulatedSignal", "linear_model(motor",
                 "export_modes(deck", "write_dataset(dataset"):
        assert name in text


def test_experiments_export_their_functions():
    import stickslip.experiments as experiments

    assert "load_capacity" in experiments.__all__ and "scan" in experiments.__all__
    for name in experiments.__all__:
        function = getattr(experiments, name)
        assert callable(function) and function.__doc__, name
    with pytest.raises(AttributeError):
        experiments.no_such_experiment  # noqa: B018
