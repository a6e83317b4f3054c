"""Figures (matplotlib, Agg backend): galleries of packings, curves of studies."""
