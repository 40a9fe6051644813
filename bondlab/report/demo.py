"""Deprecated: the demo pipeline moved to :mod:`bondlab.demo` (kept for one release)."""

from bondlab._deprecated import moved_module

__getattr__ = moved_module("bondlab.report.demo", "bondlab.demo")
