"""bondlab.sim."""
