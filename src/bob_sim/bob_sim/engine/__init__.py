"""Engines that step a scenario: the plain per-agent reference and the compiled batch simulator."""
