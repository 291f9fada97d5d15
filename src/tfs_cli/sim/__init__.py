"""The simulated robot cell: MuJoCo model, controller, sensors and the multi-rate loop.

Must not import torch.
"""
