"""Rollouts of policies in task settings: the paired, seeded completion-score benchmark."""
