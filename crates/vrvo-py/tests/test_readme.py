"""The crate README's Python examples run as written."""

import pathlib
import re

import pytest

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def python_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_its_three_examples():
    assert len(python_blocks()) == 3


@pytest.mark.parametrize("number", range(3))
def test_readme_example_runs(number, capsys):
    code = python_blocks()[number]
    namespace = {}
    exec(compile(code, f"{README}:python block {number}", "exec"), namespace)
    if "world" in namespace:
        # The native example: its two agents cross round the obstacle and arrive.
        assert namespace["metrics"]["all_arrived"]
    if "planner" in namespace:
        # The planner example: a command for a free step of a single integrator.
        assert namespace["kind"] == "velocity"
    if "sim" in namespace:
        assert namespace["sim"].getGlobalTime() > 0.0
