"""Batches of renders (scene × variant × engine) on Dask, from one laptop to a render farm."""
