"""The README's Python examples run as written."""

from __future__ import annotations

import re
import runpy

import pytest
from support import ROOT

TEXT = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, flags=re.S)
# The indented block after "prints" that follows each example.
PRINTS = [
    [line[4:] for line in m.split("\n") if line.strip()]
    for m in re.findall(r"```python\n[\s\S]*?```\n\nprints\n\n((?:    .*\n)+)", TEXT)
]


def _words(line: str) -> list[str]:
    """The line's words with numbers replaced by a placeholder, so round-off-level
    digits (1.8e-15 vs 7.1e-15) do not matter but every word does."""
    return [re.sub(r"^[-+(\[]*\d[\d.e+-]*[)\],]*$", "#", w) for w in line.split()]


def test_readme_has_examples():
    assert BLOCKS and len(PRINTS) == len(BLOCKS)


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index, tmp_path, monkeypatch, capsys):
    """Each example, run from a scratch folder that sees the repository's scenarios (so the
    files an example writes land there), prints what the README says it prints, up to the
    digits of round-off and timing."""
    script = tmp_path / f"example_{index}.py"
    script.write_text(BLOCKS[index])
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out.strip().splitlines()
    shown = PRINTS[index]
    assert len(out) == len(shown)
    for got, want in zip(out, shown, strict=True):
        assert _words(got) == _words(want)
