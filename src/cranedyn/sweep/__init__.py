"""Parameter studies: the sweep file and its cases (spec), their execution on dask.distributed
(run), the resumable Zarr store (store), and plots of a finished study (plot)."""
