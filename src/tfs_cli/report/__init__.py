"""Tables and figures from benchmark records and world-model evaluations."""
