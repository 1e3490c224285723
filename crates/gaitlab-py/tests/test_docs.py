"""Every Python snippet of README.md and docs/python.md runs as written, from a folder outside
the repository (a new user's working folder)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
PAGES = ["README.md", "docs/python.md"]


def snippets():
    for page in PAGES:
        text = (ROOT / page).read_text()
        for i, block in enumerate(re.findall(r"```python\n(.*?)```", text, re.S)):
            yield pytest.param(block, id=f"{page}-{i}")


def test_the_pages_have_snippets():
    assert len(list(snippets())) >= 2


@pytest.mark.parametrize("code", list(snippets()))
def test_a_snippet_runs_outside_the_repository(code, tmp_path):
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
