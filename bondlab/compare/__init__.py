"""bondlab.compare."""
