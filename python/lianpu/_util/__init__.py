"""Plumbing every stage shares: files, TOML, budgets, optional extras, progress, checks."""
