"""Baselines our learner is compared with."""
