"""The TacForeSight paper's published numbers (real xArm7 robot, 20 trials per cell), typed from the tex.

Completion scores are in percent as printed; each constant names its table.
"""

from __future__ import annotations

# paper Table I (tab:task_performance): completion score (%) per policy and setting.
TABLE_I = {
    "dp":           {"wiping": 70, "swiping": 35, "adjustment": 30, "locking": 10, "insertion": 15,
                     "wiping_p": 0, "swiping_p": 0, "adjustment_p": 0},
    "dp_tf":        {"wiping": 80, "swiping": 40, "adjustment": 35, "locking": 30, "insertion": 15,
                     "wiping_p": 25, "swiping_p": 0, "adjustment_p": 35},
    "kinedex":      {"wiping": 30, "swiping": 35, "adjustment": 25, "locking": 45, "insertion": 30,
                     "wiping_p": 10, "swiping_p": 0, "adjustment_p": 0},
    "foar":         {"wiping": 50, "swiping": 50, "adjustment": 35, "locking": 25, "insertion": 20,
                     "wiping_p": 30, "swiping_p": 0, "adjustment_p": 25},
    "rdp":          {"wiping": 85, "swiping": 50, "adjustment": 25, "locking": 55, "insertion": 0,
                     "wiping_p": 35, "swiping_p": 65, "adjustment_p": 0},
    "tacforesight": {"wiping": 100, "swiping": 85, "adjustment": 70, "locking": 80, "insertion": 60,
                     "wiping_p": 90, "swiping_p": 85, "adjustment_p": 85},
}

# Sec. IV-C text beside paper Table I: Ours' averages over the nominal and the perturbation columns (%).
TABLE_I_AVERAGES = {"tacforesight": {"nominal": 79.0, "perturbation": 86.7}}

# paper Table II (tab:condition_ablation): world-model conditioning, latent metrics on held-out data.
TABLE_II = {
    "none":   {"mse": 0.027, "cosine": 0.954, "kl_sym": 0.014},
    "rgb":    {"mse": 0.025, "cosine": 0.973, "kl_sym": 0.013},
    "state":  {"mse": 0.022, "cosine": 0.975, "kl_sym": 0.011},
    "wrench": {"mse": 0.017, "cosine": 0.992, "kl_sym": 0.009},
}

# paper Table III (tab:policy_ablation): completion score (%) of the policy ablations.
TABLE_III = {
    "parallel_fusion":      {"wiping": 80, "wiping_p": 25, "swiping_p": 10},
    "no_force_condition":   {"wiping": 70, "wiping_p": 50, "swiping_p": 75},
    "no_predicted_tactile": {"wiping": 65, "wiping_p": 15, "swiping_p": 15},
    "no_cross_attention":   {"wiping": 100, "wiping_p": 65, "swiping_p": 0},
    "no_adaptive_gate":     {"wiping": 90, "wiping_p": 65, "swiping_p": 75},
    "tacforesight":         {"wiping": 100, "wiping_p": 85, "swiping_p": 90},
}

# Sec. IV-D text beside paper Table III: mean perturbation recovery time (s), with and without the gate.
RECOVERY_S = {"tacforesight": 2.56, "no_adaptive_gate": 4.06}

# Sec. I: TacForeSight's real-time inference rate (Hz) on an RTX 4090D GPU.
INFERENCE_HZ = {"tacforesight": 20.0}
