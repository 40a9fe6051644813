"""bondlab.io."""
