"""Figures (matplotlib) and the animation of a run, and the analysis figures."""
