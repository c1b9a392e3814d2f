"""Write the API reference pages from the packages' ``__all__`` (run after adding names).

    python docs/api/write_pages.py

The pages are committed; `tests/test_docs.py` fails when a public name is missing.
"""

from __future__ import annotations

import importlib
import inspect
import pathlib

HERE = pathlib.Path(__file__).parent
PAGES = {
    "dharm": "The package: models, kinematics, measures, the main job's entry points, errors.",
    "dharm.se3": "Pose helpers at the API edge (rotations by scipy).",
    "dharm.ik": "Inverse kinematics: options, the reusable solver, methods, results.",
    "dharm.singularity": "Measures, the parallel index, maps, escapes and the catalogue.",
    "dharm.motion": "Paths, screening, replanning, tracking and the real-time guard.",
    "dharm.app": "Task files, the check pipeline and its judge, reports, fleets.",
    "dharm.viz": "Pictures: the arm in 3-D, sweeps, animations.",
    "dharm.bringup": "Bring-up: self-tests and model comparison.",
    "dharm.calibrate": "Calibration: tool centre point and parameter identification.",
    "dharm.learn": "Learned IK warm start (extra ``learn``).",
    "dharm.distributed": "Work on a Dask cluster (extra ``dask``).",
}


def public(mod) -> list[str]:
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [
            n
            for n, v in vars(mod).items()
            if not n.startswith("_")
            and callable(v)
            and getattr(v, "__module__", "").startswith(mod.__name__)
        ]
    return [n for n in names if n != "__version__"]


_SEEN: set[int] = set()


def entry(modname: str, name: str, obj) -> str:
    if inspect.ismodule(obj):
        page = obj.__name__ if obj.__name__ in PAGES else None
        return (
            f"* `{name}`: "
            + (f":doc:`{page}`" if page else (obj.__doc__ or "").split("\n")[0])
            + "\n"
        )
    if inspect.isclass(obj):
        kind = "exception" if issubclass(obj, BaseException) else "class"
        extra = "" if kind == "exception" else "   :members:\n"
        if id(obj) in _SEEN:  # re-exported: documented once, listed here too
            extra += "   :no-index:\n"
        _SEEN.add(id(obj))
        return f".. auto{kind}:: {name}\n{extra}\n"
    if callable(obj):
        again = "   :no-index:\n" if id(obj) in _SEEN else ""
        _SEEN.add(id(obj))
        return f".. autofunction:: {name}\n{again}\n"
    return f".. autodata:: {name}\n   :no-value:\n\n"


def main() -> None:
    written = []
    for modname, blurb in PAGES.items():
        try:
            mod = importlib.import_module(modname)
        except ImportError:
            continue
        title = f"``{modname}``"
        text = f"{title}\n{'=' * len(title)}\n\n{blurb}\n\n.. currentmodule:: {modname}\n\n"
        names = public(mod)
        modules = [n for n in names if inspect.ismodule(getattr(mod, n))]
        if modules:
            text += (
                "Subpackages:\n\n"
                + "".join(entry(modname, n, getattr(mod, n)) for n in modules)
                + "\n"
            )
        for name in names:
            if name not in modules:
                text += entry(modname, name, getattr(mod, name))
        (HERE / f"{modname}.rst").write_text(text, encoding="utf-8")
        written.append(modname)
    index = "API reference\n=============\n\nEvery public name, with units and shapes.\n\n"
    index += ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {m}\n" for m in written)
    (HERE / "index.rst").write_text(index, encoding="utf-8")


if __name__ == "__main__":
    main()
