"""The public API: every exported name resolves; import stays light."""

from __future__ import annotations

import subprocess
import sys

import dharm


def test_every_exported_name_resolves():
    for name in dharm.__all__:
        assert getattr(dharm, name) is not None, name


def test_contract_names_exist():
    for path in (
        "singularity.scan",
        "singularity.escape",
        "singularity.catalog",
        "motion.line",
        "motion.arc",
        "motion.waypoints",
        "screen",
        "track",
        "Guard",
        "measures",
        "Robot.from_dh",
        "Robot.from_urdf",
        "Robot.ik",
        "Robot.ik_all",
        "Robot.ik_path",
        "Robot.parallel_index",
    ):
        obj = dharm
        for part in path.split("."):
            obj = getattr(obj, part)
        assert callable(obj), path


def test_import_does_not_load_numba_scipy_or_matplotlib():
    code = (
        "import sys, dharm; print(any(m in sys.modules for m in ('numba', 'scipy', 'matplotlib')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_root_motion_functions_have_the_real_signatures():
    # dharm.track / screen / replan are the motion functions themselves (loaded on first
    # use), so their signatures are the real ones: no **options checked at run time.
    import inspect

    from dharm.motion.controllers import TrackOptions
    from dharm.motion.replanning import replan
    from dharm.motion.screening import screen
    from dharm.motion.tracking import track

    assert (dharm.track, dharm.screen, dharm.replan) == (track, screen, replan)
    for func in (dharm.track, dharm.screen, dharm.replan):
        kinds = [p.kind for p in inspect.signature(func).parameters.values()]
        assert inspect.Parameter.VAR_KEYWORD not in kinds, func
    options = inspect.signature(dharm.track).parameters["options"]
    assert options.kind is inspect.Parameter.KEYWORD_ONLY and "TrackOptions" in str(
        options.annotation
    )
    assert TrackOptions().damping == inspect.signature(dharm.track).parameters["damping"].default


def test_import_does_not_load_motion():
    code = "import sys, dharm; print(any(m.startswith('dharm.motion') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
