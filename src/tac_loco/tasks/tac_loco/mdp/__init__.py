"""TAC-LOCO-specific MDP terms; generic ones live in ``tac_loco.envs.mdp``."""
