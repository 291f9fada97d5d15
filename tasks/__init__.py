"""Task specs (YAML), shipped as package data."""
