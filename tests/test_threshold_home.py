"""The default state thresholds on P (0.95 warning, 0.99 critical) have one home.

`dharm.kernels.defaults` holds them; `Thresholds`, `screen`'s shortcuts, the learned IK's
penalty and drop line, the self-motion escape's target and the CLI's printed legend read
them from there, so changing the home changes every reader. The test reads the source
with `ast`: a float literal 0.95 or 0.99 in code, or in the text of an f-string, outside
the kernels is a second home.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np

import dharm
from dharm.kernels import defaults

SRC = Path(__file__).resolve().parents[1] / "src" / "dharm"
VALUES = (defaults.P_WARNING, defaults.P_CRITICAL)
#: Files whose 0.95 is another quantity, with what it is.
OTHER_QUANTITY = {
    "learn/log.py": "the share of a log's values that look like degrees",
    "viz/animation.py": "a text position in axes coordinates",
}


def _second_homes(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Constant) and isinstance(node.value, float):
            if node.value in VALUES:
                found.append(f"line {node.lineno}: {node.value}")
        elif isinstance(node, ast.JoinedStr):  # printed text, e.g. a legend
            for part in node.values:
                if isinstance(part, ast.Constant) and any(f"{v:g}" in part.value for v in VALUES):
                    found.append(f"line {node.lineno}: {part.value!r}")
    return found


def test_no_reader_writes_the_thresholds_again():
    assert VALUES == (0.95, 0.99)  # the test would find nothing if these changed
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("kernels/") or rel in OTHER_QUANTITY:
            continue
        if hits := _second_homes(path):
            found[rel] = hits
    assert not found, f"read P_WARNING / P_CRITICAL from dharm.kernels.defaults: {found}"


def test_the_readers_agree_with_the_home(capsys):
    import inspect

    from dharm.cli import main
    from dharm.learn import dataset, training

    th = dharm.singularity.Thresholds()
    assert (th.p_warning, th.p_critical) == VALUES
    screen = inspect.signature(dharm.screen).parameters
    assert (screen["warn"].default, screen["critical"].default) == VALUES
    assert (training.P_THRESHOLD, dataset.P_MAX) == VALUES
    try:
        main(["measures", "ur5", *map(str, np.zeros(6))])
    except SystemExit as exc:
        assert exc.code == 0
    legend = capsys.readouterr().out.splitlines()[-1]
    assert f"P {th.p_warning:g}/{th.p_critical:g}" in legend
    assert f"σ_min {th.sigma_warning:g}/{th.sigma_critical:g}" in legend
