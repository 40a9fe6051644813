"""bondlab.report."""
