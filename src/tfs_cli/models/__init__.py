"""Pure nn.Modules: tactile tokenizer, force encoder, latent predictor, SIGReg, the world model.

Must not read files or know about tasks.
"""
