"""The README's Python examples run as written and print what the README says they print.

Words must match exactly. Numbers are compared with stated tolerances: a number of magnitude
1e-6 or more (objectives, angles, coordinates, iteration counts) must agree to one unit in
its last printed digit (a value at a rounding boundary may print either way); a smaller one is
a round-off-level measurement (a torque error of 2e-16 N m, say), whose digits depend on the
machine's floating-point libraries, so it must only not exceed 100 times the printed value;
and where such a measurement is largest (``at t = 0.1 s, joint 1``) is round-off too, so a
check's location is not compared when its measured value is below 1e-6.
"""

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
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _split(line: str) -> tuple[str, list[str]]:
    """The line with its numbers replaced by '#', and the numbers as printed (a round-off
    measurement's location dropped, see the module docstring)."""
    check = re.match(
        r"(\s*[\w.]+: )([-+\d.e]+)( .*?\(tolerance [^)]*\))( at .*)?( ok| FAILED)$", line
    )
    if check and check.group(4) and abs(float(check.group(2))) < 1e-6:
        line = check.group(1) + check.group(2) + check.group(3) + " at ..." + check.group(5)
    return NUMBER.sub("#", line), NUMBER.findall(line)


def _last_digit(text: str) -> float:
    """One unit in the last printed digit of a number such as ``5.31958`` or ``2.2e-16``."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def _agree(got: str, want: str) -> bool:
    g, w = float(got), float(want)
    if abs(w) < 1e-6:
        return abs(g) <= 100 * abs(w) + 1e-300
    return abs(g - w) <= _last_digit(want) * (1 + 1e-9)


def test_readme_has_examples():
    assert BLOCKS and len(PRINTS) == len(BLOCKS)


def test_the_comparison_is_not_blind():
    assert _agree("5.31958", "5.31958") and _agree("2.0e-16", "2.2e-16")
    assert not _agree("5.325", "5.321") and not _agree("0.638", "0.693")
    assert not _agree("3e-13", "2.2e-16") and not _agree("541.2", "54.12")


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index, tmp_path, monkeypatch, capsys):
    """Each example, run from a scratch folder that sees the repository's scenarios (so the
    files an example writes land there), prints what the README says it prints."""
    script = tmp_path / f"example_{index}.py"
    script.write_text(BLOCKS[index])
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out.strip().splitlines()
    shown = PRINTS[index]
    assert len(out) == len(shown)
    for got, want in zip(out, shown, strict=True):
        (gw, gn), (ww, wn) = _split(got), _split(want)
        assert gw == ww, f"words differ:\n  got  {got}\n  want {want}"
        bad = [(g, w) for g, w in zip(gn, wn, strict=True) if not _agree(g, w)]
        assert not bad, f"numbers differ {bad}:\n  got  {got}\n  want {want}"
