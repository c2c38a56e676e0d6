"""thesis_lib: the shared library behind the notebooks.

A reproduction of G. M. Maciel, *Compensação de Posicionamento Angular de um Manipulador
Robótico Sobre uma Base com Três Graus de Liberdade*, undergraduate thesis, UFJF, 2016.

Radians everywhere inside the library; degrees only at the edges (servo commands and the
tables the thesis prints in degrees). A base attitude is (roll, pitch, yaw) everywhere; every
angle wrap returns (−π, π]. The folders are the layers; data flows one way, and a module
imports only from its own layer or a lower one (``ARCHITECTURE.md``, written by
``tools/architecture.py``; checked by ``tests/test_architecture.py``)::

    core        angles, rotations, symbolic, satellite, topocentric, hardware   Ch. 2, Fig 1
    data        conditioning, recordings, datasets, synthetic, sea              §5.2, Eq 5.1
    sensors     attitude (tilt, heading), mems (how the sensors sense)          §3.1–3.2
    estimators  normality, kalman, tuning, orientation (+ qfilter)              §3.3, §5.2–5.3
    arm         kinematics, dh, ik                                              §2.4–2.5, App. B
    devices     protocol, prototype, twin, i2c                                  §4.3
    studies     one module per experiment, end to end                           §5.1–5.4, §6
    figures     one function per thesis figure, figNN()                         every figure
    classroom   the notebooks' checks, widgets, the browser widget

``paths`` (where things live) sits below every layer and ``nbsetup`` (imported first by every
notebook) above them.

Short names: the modules that issues, notebooks and users call by their flat name before the
folders existed keep working — ``from thesis_lib import ik``, ``thesis_lib.twin.Twin``,
``python -m thesis_lib.twin`` — through :data:`SHORT_NAMES`: importing ``thesis_lib.<short>``
gives the very module object of its folder (one module, two names; never a copy).
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys

__version__ = "0.2.0"

#: The layers, bottom to top; each is a sub-package (folder) of ``thesis_lib``. ``paths`` and
#: the package itself sit below the first, ``nbsetup`` beside the last.
LAYERS: tuple[str, ...] = ("core", "data", "sensors", "estimators", "arm", "devices", "studies",
                           "figures", "classroom")

#: Loose modules, with the layer they belong to (``None``: below every layer).
LOOSE: dict[str, str | None] = {"paths": None, "nbsetup": "classroom"}

#: Flat name → module in its layer folder.
SHORT_NAMES: dict[str, str] = {
    "angles": "core.angles", "rotations": "core.rotations", "symbolic": "core.symbolic",
    "satellite": "core.satellite", "topocentric": "core.topocentric",
    "hardware": "core.hardware",
    "conditioning": "data.conditioning", "recordings": "data.recordings",
    "datasets": "data.datasets", "synthetic": "data.synthetic", "sea": "data.sea",
    "sensing": "sensors.mems",
    "normality": "estimators.normality", "kalman": "estimators.kalman",
    "tuning": "estimators.tuning", "orientation": "estimators.orientation",
    "kinematics": "arm.kinematics", "dh": "arm.dh", "ik": "arm.ik",
    "protocol": "devices.protocol", "prototype": "devices.prototype", "twin": "devices.twin",
    "i2c": "devices.i2c", "calibrate": "devices.calibrate",
    "webwidget": "classroom.webwidget",
}


def real_name(name: str) -> str | None:
    """The module a short name stands for (``thesis_lib.ik.dls`` → ``thesis_lib.arm.ik.dls``),
    or None when ``name`` is not under a short name."""
    head, _, rest = name.removeprefix(__name__ + ".").partition(".")
    if not name.startswith(__name__ + ".") or head not in SHORT_NAMES:
        return None
    return f"{__name__}.{SHORT_NAMES[head]}" + (f".{rest}" if rest else "")


class ShortNameFinder(importlib.abc.MetaPathFinder, importlib.abc.InspectLoader):
    """Import hook of :data:`SHORT_NAMES`: ``thesis_lib.<short>[.sub]`` is the real module
    (imported under its real name, then also entered under the short one), and ``python -m
    thesis_lib.<short>`` runs the real module's code."""

    def find_spec(self, fullname, path=None, target=None):
        real = real_name(fullname)
        if real is None:
            return None
        spec = importlib.util.find_spec(real)
        if spec is None:
            return None
        return importlib.machinery.ModuleSpec(
            fullname, self, is_package=spec.submodule_search_locations is not None)

    def create_module(self, spec):
        module = importlib.import_module(real_name(spec.name))
        self._spec_of = getattr(self, "_spec_of", {})
        self._spec_of[spec.name] = module.__spec__
        return module

    def exec_module(self, module) -> None:
        # the import system wrote the short name's spec on the module: give it its own back
        spec = getattr(self, "_spec_of", {}).pop(module.__spec__.name, None)
        if spec is not None:
            module.__spec__ = spec

    def get_code(self, fullname):
        real = real_name(fullname)
        spec = importlib.util.find_spec(real)
        return spec.loader.get_code(real)

    def get_source(self, fullname):
        real = real_name(fullname)
        return importlib.util.find_spec(real).loader.get_source(real)

    def is_package(self, fullname) -> bool:
        spec = importlib.util.find_spec(real_name(fullname))
        return spec.submodule_search_locations is not None


if not any(isinstance(f, ShortNameFinder) for f in sys.meta_path):
    sys.meta_path.insert(0, ShortNameFinder())


def __getattr__(name: str):
    if name in SHORT_NAMES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + list(SHORT_NAMES))
