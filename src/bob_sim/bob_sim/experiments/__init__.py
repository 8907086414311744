"""Experiments: parameter sweeps, the paper's figures and report, and drawings of runs."""
