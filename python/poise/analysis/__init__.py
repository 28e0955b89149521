"""Offline analysis: workspace sweeps, metrics, plots (never called from the 1 kHz tick)."""
