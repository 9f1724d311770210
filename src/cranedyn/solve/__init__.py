"""Integrating the equations: the readable NumPy Newmark reference, the compiled O(N) kernel,
and :func:`simulate`, which runs a scenario through one of them into a Result."""
