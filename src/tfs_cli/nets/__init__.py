"""The network parts every method builds on: the world model (TacForceWM and its streaming form) with
its tactile tokenizer, force encoder, predictor and SIGReg; vision encoders, the tactile interaction
and gate, the observation encoder, normalisation, the U-Net and the flow-matching and diffusion heads;
`ChunkPolicy`, the base of the learned policies. Pure torch: no data files, stores or tasks (the one
file read is DINOv2's weights)."""
