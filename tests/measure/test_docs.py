"""The examples of docs/measure.md run as written."""

from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "measure.md"


def _examples():
    return [block.split("```", 1)[0] for block in DOC.read_text().split("```python\n")[1:]]


@pytest.mark.parametrize("code", _examples())
def test_docs_example_runs(code):
    exec(compile(code, str(DOC), "exec"), {})
