"""Figures and tables rebuilt from the logs and metrics files (no simulator needed)."""
