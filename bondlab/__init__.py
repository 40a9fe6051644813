"""bondlab — IR bonding-wave experiments, DCB adhesion energies and a bonding-wave simulator.

The public API is listed in ``__all__``; subpackages (``bondlab.io``, ``bondlab.vision``,
``bondlab.energy``, ``bondlab.sim``, ``bondlab.synth``, ``bondlab.compare``,
``bondlab.report``) hold the stages of the pipeline described in the README.
"""

from bondlab.errors import BondlabError, InputError, SolverError

__version__ = "0.1.0"

__all__ = ["BondlabError", "InputError", "SolverError", "__version__"]
