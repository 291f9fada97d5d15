"""Task classes: scenes, randomisation, scoring and perturbations read from tasks/*.yaml."""
