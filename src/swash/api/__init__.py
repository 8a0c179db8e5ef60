"""The Python API: every analysis as one function, and the one place where defaults are resolved.

Each function takes loaded specs (:func:`load_spec`) or model Designs, and values in SI or
as strings with units (``omega="3000rpm"``, ``theta="0deg:30deg"``; a speed or an angle in a
string carries its unit, as on the command line). It fills what is not given from the spec's
own tables ([operating], [sweep], [stops]) and then from the defaults (:mod:`.defaults`),
checks every value against the parameter registry, and returns a result whose ``as_dict()``
is exactly the document the matching command prints with ``--json``. Bad input raises
:class:`swash.errors.InputError` naming the option (``--omega``) or the spec table it came
from (``[sweep] range``); suspicious input that is computed all the same is noted in the
result's ``notes`` and issued as a :class:`swash.errors.SwashNote` warning.

One module per analysis (``dal``, ``convert``, ``bifurcate``, ``check``, ``map``, ``tolerance``,
``simulation``, ``cycle``, ``control``, ``periodic``, ``report``), the inputs they share
(:mod:`.inputs`), their notes (:mod:`.notes`) and the option defaults (:mod:`.defaults`).
"""

from __future__ import annotations

from ..io.spec_files import load_spec
from .bifurcate import bifurcate
from .check import check
from .control import control  # the modules and their functions share names: bind the functions
from .convert import convert
from .cycle import cycle
from .dal import dal
from .inputs import envelope
from .loop import loop
from .map import stability_map
from .periodic import periodic
from .report import report
from .simulation import simulate
from .tolerance import tolerance

__all__ = ["bifurcate", "check", "control", "convert", "cycle", "dal", "envelope", "load_spec", "loop", "periodic", "report",
           "simulate", "stability_map", "tolerance"]
