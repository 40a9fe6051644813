"""bondlab.energy."""
