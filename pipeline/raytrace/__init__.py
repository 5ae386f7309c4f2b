"""Course §10: a Whitted ray tracer on the scene model, with a NumPy bounding-volume hierarchy."""
