"""Task classes: scenes, randomisation, scoring and perturbations read from their settings in specs/*.yaml."""
