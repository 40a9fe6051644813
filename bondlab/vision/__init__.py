"""bondlab.vision."""
