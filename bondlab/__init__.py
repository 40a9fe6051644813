"""bondlab — IR bonding-wave experiments, DCB adhesion energies and a bonding-wave simulator.

The public API is listed in ``__all__``; subpackages (``bondlab.io``, ``bondlab.vision``,
``bondlab.energy``, ``bondlab.sim``, ``bondlab.synth``, ``bondlab.compare``,
``bondlab.report``) hold the stages of the pipeline described in the README.

Every module logs to ``logging.getLogger(__name__)`` (batch progress and skips, dropped
frames, fallbacks); as a library, bondlab adds only a ``NullHandler``: configure logging
(``logging.basicConfig(level=logging.INFO)``) to see the records.
"""

import logging

from bondlab.errors import BondlabError, InputError, SolverError

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"

__all__ = ["BondlabError", "InputError", "SolverError", "__version__"]
