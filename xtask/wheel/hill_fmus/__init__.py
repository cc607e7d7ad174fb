"""The Hill-type muscle FMUs of hill_cosim, as files.

``path(id, fmi=2)`` is the installed ``.fmu`` of one model (FMI 2.0 or 3.0), ``ids()`` the model
identifiers, ``experiments()`` the names of the experiment files of the paper's E1-E6 (JSON, read
by the ``hill`` master of hill_cosim) and ``experiment(name)`` the path of one. The package holds
files only; import them with any FMI importer, e.g. ``fmpy.simulate_fmu(str(path("muscle")))``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Tuple

__version__ = "@VERSION@"
__all__ = ["__version__", "experiment", "experiments", "ids", "path"]

_HERE = Path(__file__).resolve().parent
_FMUS = _HERE / "fmus"
_EXPERIMENTS = _HERE / "experiments"


def ids() -> Tuple[str, ...]:
    """The model identifiers of the FMUs (the file names without ``.fmu``), sorted."""
    return tuple(sorted(p.stem for p in (_FMUS / "fmi2").glob("*.fmu")))


def path(id: str, fmi: int = 2) -> Path:
    """The installed FMU file of the model ``id`` for FMI version ``fmi`` (2 or 3).

    Raises ``ValueError`` for another version and ``KeyError`` for an unknown identifier.
    """
    if fmi not in (2, 3):
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    p = _FMUS / f"fmi{fmi}" / f"{id}.fmu"
    if not p.is_file():
        raise KeyError(f"no FMU {id!r} (known: {', '.join(ids())})")
    return p


def experiments() -> Tuple[str, ...]:
    """The names of the experiment files (e.g. ``"e5_muscles.json"``), sorted."""
    return tuple(sorted(p.name for p in _EXPERIMENTS.glob("*.json")))


def experiment(name: str) -> Path:
    """The installed experiment file ``name`` (with or without ``.json``).

    Raises ``KeyError`` for an unknown name.
    """
    file = name if name.endswith(".json") else f"{name}.json"
    p = _EXPERIMENTS / file
    if not p.is_file():
        raise KeyError(f"no experiment file {name!r} (known: {', '.join(experiments())})")
    return p
