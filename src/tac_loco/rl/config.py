"""The paper's training hyperparameters as an rsl_rl 5.5.1 ``OnPolicyRunner`` train config."""

from __future__ import annotations

from typing import Any

ACTOR_CLASS = "tac_loco.rl.models:TacLocoActor"
CRITIC_CLASS = "tac_loco.rl.models:TwoHeadCritic"
ALGORITHM_CLASS = "tac_loco.rl.ppo:TwoStreamPPO"
PPO_HYPERPARAMETERS = {
    "learning_rate": 1e-3,
    "schedule": "adaptive",
    "desired_kl": 0.01,
    "clip_param": 0.2,
    "gamma": 0.99,
    "lam": 0.95,
    "num_learning_epochs": 5,
    "num_mini_batches": 4,
    "value_loss_coef": 1.0,
    "use_clipped_value_loss": True,
    "entropy_coef": 0.01,
    "max_grad_norm": 1.0,
}
"""The paper's PPO table (learning rate, adaptive schedule, KL, clip, discount, GAE, epochs, mini-batches); the
loss coefficients and the gradient clip are rsl_rl's usual locomotion values (the paper gives none)."""


def runner_settings(
    *,
    num_steps_per_env: int,
    max_iterations: int,
    save_interval: int,
    experiment_name: str,
    run_name: str = "",
    logger: str = "tensorboard",
    print_model: bool = False,
    tf32: bool = False,
    cuda_graph: bool = False,
    cuda_graph_update: bool = False,
) -> dict[str, Any]:
    """The keys of an rsl_rl train config that describe the run rather than the learner (shared by every task's
    learner-config factory; ``train.py`` sets them from ``train.*``)."""
    return {
        "seed": 1,
        "num_steps_per_env": num_steps_per_env,
        "max_iterations": max_iterations,
        "save_interval": save_interval,
        "experiment_name": experiment_name,
        "run_name": run_name,
        "logger": logger,
        "check_for_nan": True,
        "print_model": print_model,
        "tf32": tf32,
        "cuda_graph": cuda_graph,
        "cuda_graph_update": cuda_graph_update,
    }


def tac_loco_train_cfg(
    *,
    tactile: bool = True,
    gripper: bool = True,
    max_iterations: int = 10000,
    num_steps_per_env: int = 24,
    beta_steps: int = 9000,
    adaptation_interval: int = 20,
    roa_coef_schedule: tuple[float, float, int, int] = (0.0, 0.1, 3000, 7000),
    learning_rate: float = 1e-3,
    entropy_coef: float = 0.01,
    init_std: float = 1.0,
    obs_normalization: bool = True,
    save_interval: int = 500,
    experiment_name: str = "tac_loco",
    run_name: str = "",
    logger: str = "tensorboard",
    print_model: bool = False,
    tf32: bool = False,
    cuda_graph: bool = False,
    cuda_graph_update: bool = False,
) -> dict[str, Any]:
    """A fresh train-config dict for ``OnPolicyRunner(env, cfg, log_dir, device)``.

    ``tactile=False`` drops the tactile encoder and the tactile group from the actor and critic (proprio-only
    variants); ``gripper=False`` gives the manipulation head 6 outputs (fixed-gripper variant, 18 actions).
    ``max_iterations`` is for the caller's ``runner.learn``; rsl_rl's runner does not read it. ``print_model``
    prints the actor and critic when the algorithm is built; ``tf32`` lets ``TacLocoRunner`` turn on TF32 matmuls
    on CUDA (faster updates at about 1e-3 relative error in each matmul); ``cuda_graph`` has it replay each rollout
    as one captured CUDA graph (``TacLocoRunner._collect``), ``cuda_graph_update`` each PPO update
    (``TwoStreamPPO``'s ``graph_update``).
    """
    tactile_groups = ["tactile"] if tactile else []
    obs_groups = {
        "actor": ["policy"],
        "critic": ["policy", "privileged", *tactile_groups],
        "history": ["history"],
        "privileged": ["privileged"],
    }
    if tactile:
        obs_groups["tactile"] = ["tactile"]
    run = runner_settings(
        num_steps_per_env=num_steps_per_env,
        max_iterations=max_iterations,
        save_interval=save_interval,
        experiment_name=experiment_name,
        run_name=run_name,
        logger=logger,
        print_model=print_model,
        tf32=tf32,
        cuda_graph=cuda_graph,
        cuda_graph_update=cuda_graph_update,
    )
    return {
        **run,
        "obs_groups": obs_groups,
        "actor": {
            "class_name": ACTOR_CLASS,
            "head_outputs": [12, 7 if gripper else 6],
            "backbone_dims": [256],
            "head_dims": [[256, 128], [256, 128]],
            "tactile_encoder_dims": [128],
            "tactile_latent_dim": 32,
            "privileged_encoder_dims": [256, 128],
            "history_encoder_dims": [512, 256, 128],
            "latent_dim": 96,
            "activation": "elu",
            "obs_normalization": obs_normalization,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": init_std, "std_type": "scalar"},
        },
        "critic": {
            "class_name": CRITIC_CLASS,
            "backbone_dims": [256],
            "head_dims": [[256, 128, 64], [256, 128, 64]],
            "activation": "elu",
            "obs_normalization": obs_normalization,
        },
        "algorithm": {
            "class_name": ALGORITHM_CLASS,
            "reward_groups": ["loco", "manip"],
            "beta_start": 0.0,
            "beta_end": 1.0,
            "beta_steps": beta_steps,
            "adaptation_interval": adaptation_interval,
            "roa_coef_schedule": list(roa_coef_schedule),
            **PPO_HYPERPARAMETERS,
            "learning_rate": learning_rate,
            "entropy_coef": entropy_coef,
            "action_bound_coef": 0.0,
            "adaptation_action_coef": 0.0,
        },
    }
