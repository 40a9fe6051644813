"""bondlab.synth."""
