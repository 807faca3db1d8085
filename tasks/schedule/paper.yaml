# @package _global_
# The learner factories' own schedule (tac_loco.rl.config): the advantage-mixing ramp over the paper's 9000 updates,
# the ROA coefficient ramp from update 3000 over 7000, and train.py's 10,000 iterations on a GPU (ours: the paper
# gives no count). Nothing to set: this file only names the default.
