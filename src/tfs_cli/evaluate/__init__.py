"""Evaluation of trained runs (`tfs eval`): a world model's forecast metrics on a split, the arrays and
drawings of the paper's latent and gate figures, and the world-model condition study (Table II)."""
