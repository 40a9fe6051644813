"""Deprecated: the synthetic campaign moved to :mod:`bondlab.synth.campaign` (one release)."""

from bondlab._deprecated import moved_module

__getattr__ = moved_module("bondlab.compare.campaign", "bondlab.synth.campaign")
