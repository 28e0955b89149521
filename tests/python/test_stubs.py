"""python/poise/_core.pyi against the built module (tools/stubs.py --check): a
binding changed without its stub fails here, with the diff."""
import pathlib
import subprocess
import sys

import pytest

TOOL = pathlib.Path(__file__).resolve().parents[2] / "tools" / "stubs.py"


def _check(*args):
    return subprocess.run([sys.executable, str(TOOL), "--check", *args], capture_output=True, text=True)


def test_core_stub_matches_the_built_module():
    run = _check()
    if run.returncode != 0:
        pytest.fail(f"{run.stderr}\n{run.stdout}", pytrace=False)


def test_check_reports_a_drift_with_its_diff(tmp_path):
    # The committed stub with one signature changed, as a binding edit without --write would leave it.
    stale = tmp_path / "_core.pyi"
    text = (TOOL.parent.parent / "python" / "poise" / "_core.pyi").read_text()
    line = "def smooth_ramp(u: typing.SupportsFloat | typing.SupportsIndex) -> float:"
    assert line in text
    stale.write_text(text.replace(line, line.replace("-> float", "-> int")))
    run = _check("--stub", str(stale))
    assert run.returncode == 1
    assert "-" + line.replace("-> float", "-> int") in run.stdout and "+" + line in run.stdout
    assert "python tools/stubs.py --write" in run.stderr
