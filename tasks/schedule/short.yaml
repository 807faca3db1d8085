# @package _global_
# The paper schedule with every iteration count times 0.2, for all TAC-LOCO variants alike (ours, for short GPU
# leases: docs/results.md): 2000 iterations, the advantage-mixing ramp over 1800 updates, the ROA coefficient ramp
# from update 600 over 1400. The PPO settings, the env and the network sizes stay the paper's.
train:
  max_iterations: 2000
agent:
  algorithm:
    beta_steps: 1800
    roa_coef_schedule: [0.0, 0.1, 600, 1400]
