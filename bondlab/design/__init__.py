"""``bondlab design``: will a pattern bond on a given substrate, and with what margin?

The first tier is the static energy screen (well under a second):

* :mod:`~bondlab.design.path` — bonded width wc(x) and Eac = Ea·wc/w along the path;
* :mod:`~bondlab.design.substrate` — the substrate and the elastic cost El = D κ²/2
  (IV.15, IV.16, waviness II.18);
* :mod:`~bondlab.design.trench` — does the plate come back into adhesion range after a
  trench;
* :mod:`~bondlab.design.floor` — does the plate reach a cavity's floor (the depth
  criterion: a cavity within the adhesion range is bonded shut);
* :mod:`~bondlab.design.screen` — the verdict: where the front stops and why;
* :mod:`~bondlab.design.margin` — margins by bisection;
* :mod:`~bondlab.design.record` — the result record, both tiers;
* :mod:`~bondlab.design.figures` — ``--out`` picture and tables;
* :mod:`~bondlab.design.spacer` — the S17B3 spacer experiment's prediction bands;
* :mod:`~bondlab.design.command` — the command function.

The second tier simulates the scene (seconds to minutes):

* :mod:`~bondlab.design.dynamic` — one time run of the fidelity table's model;
* :mod:`~bondlab.design.front` — time to bond, velocity per zone, trench crossings;
* :mod:`~bondlab.design.confirm` — the margin confirmed by a run on each side.
"""

from bondlab.design.command import design
from bondlab.design.screen import ScreenResult, screen
from bondlab.design.substrate import Substrate, substrate_of

__all__ = ["ScreenResult", "Substrate", "design", "screen", "substrate_of"]
