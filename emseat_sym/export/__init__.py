"""Exports into other tools: one module per target, one registry entry each.

``emseat export TARGET --out DIR ...`` runs target ``TARGET`` of :data:`TARGETS`. A target
module defines ``TARGET``, an :class:`ExportTarget`: its help line, the options it adds to
its own sub-command and the function that writes its files into a staged folder
(:func:`emseat_sym.study.outdir.staged_output`, so the folder appears whole or not at
all). A new target is one new module here and one line in :data:`_MODULES`; its module
is imported only when its sub-command is built or run, and it imports its heavy libraries
inside its functions.

Examples
--------
>>> sorted(TARGETS) == sorted(_MODULES)
True
>>> get_target("zip")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: export target = 'zip' is not allowed; choose one of ...
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Callable

from emseat_sym.errors import ParameterError

__all__ = ["ExportTarget", "TARGETS", "get_target"]


@dataclass(frozen=True)
class ExportTarget:
    """One ``emseat export`` target.

    Attributes
    ----------
    name : str
        The sub-command's name.
    help : str
        One line for ``emseat export --help``.
    examples : str
        The ``examples:`` block of its ``--help``.
    add_arguments : callable
        ``add_arguments(parser)`` adds the target's own options (``--out`` and the
        parameter options are there already).
    run : callable
        ``run(args, params) -> list of Path``: check the options (raising
        :class:`~emseat_sym.errors.ParameterError` before any work), write the files and
        return them.
    """

    name: str
    help: str
    examples: str
    add_arguments: Callable
    run: Callable


_MODULES: dict[str, str] = {
    "fmu": "emseat_sym.export.fmu",
    "mcu": "emseat_sym.export.mcu",
}
"""Target name → the module that defines its ``TARGET``."""


class _Targets(Mapping):
    """The registry, importing a target's module on first use."""

    def __init__(self, modules: Mapping[str, str]):
        self._modules = modules
        self._loaded: dict[str, ExportTarget] = {}

    def __getitem__(self, name: str) -> ExportTarget:
        if name not in self._loaded:
            target = importlib.import_module(self._modules[name]).TARGET
            if target.name != name:
                raise ParameterError(f"export module {self._modules[name]} defines "
                                     f"target {target.name!r}, not {name!r}")
            self._loaded[name] = target
        return self._loaded[name]

    def __iter__(self):
        return iter(self._modules)

    def __len__(self) -> int:
        return len(self._modules)


TARGETS: Mapping[str, ExportTarget] = _Targets(_MODULES)
"""Every export target by name."""


def get_target(name: str) -> ExportTarget:
    """Target ``name``, or a ParameterError naming the targets there are."""
    if name not in _MODULES:
        raise ParameterError(f"export target = {name!r} is not allowed; choose one of "
                             f"{', '.join(_MODULES) or '(none)'}")
    return TARGETS[name]
