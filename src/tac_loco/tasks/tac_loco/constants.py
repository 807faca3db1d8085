"""The TAC-LOCO reward constants: the paper's weights and the values it leaves open, in one place.

Weights are the paper's reward table verbatim (sign included); every other field is our choice, reasoned in its
docstring and in ``docs/task.md``. Times are in seconds, distances in metres, forces in newtons.
"""

from __future__ import annotations

from dataclasses import dataclass

from tac_loco.robots.go2_wx250s import NOMINAL_TRUNK_HEIGHT


@dataclass(frozen=True, kw_only=True)
class TacLocoRewardCfg:
    """Constants and weights of every reward term; ``tac_loco_reward_groups`` builds the reward config from it."""

    # ------------------------------------------------------------------ constants the paper leaves open
    retention_distance: float = 0.03
    """d_c: object-EE distance (m) at which the retention penalty is half its maximum. The pads are 66 mm long and the
    objects 30-40 mm across, so 30 mm is about where the object leaves the pad faces: a held object (d of a few mm)
    costs nearly nothing, a lost one the full -1."""
    retention_sharpness: float = 100.0
    """alpha (1/m): the tanh goes from 12 % to 88 % of the penalty over d_c +- 10 mm, so it acts as a smooth step
    that still has a gradient a centimetre before the object slips out."""
    slip_velocity: float = 0.05
    """v_c (m/s): object speed relative to the gripper (at the object, ``grasp_relative_velocity``) counted as slip:
    1 mm per 20 ms step. A rigid hold reads zero whatever the wrist does; the compliant grasp under a wrist swinging
    at ~3 rad/s peaked at 0.04 m/s on the CPU sim (``tests/test_slip.py``); sliding out of a grasp is faster."""
    ee_position_sigma: float = 0.3
    """sigma of exp(-2 ||e||_1 / sigma^2): 0.80 at 1 cm L1 error, 0.33 at 5 cm, 0.11 at 10 cm, so the term keeps a
    gradient over the whole EE workspace (targets up to ~0.4 m from the start) and peaks sharply at the reference."""
    lin_vel_sigma: float = 0.25
    """sigma (m/s) of the forward-velocity tracking exp: the command spans 0.1-0.8 m/s, so an error of a third of that
    range already halves the reward (0.85 at 0.1 m/s, 0.37 at 0.25 m/s)."""
    yaw_rate_sigma: float = 0.25
    """sigma (rad/s) of the yaw-rate tracking exp, as for the velocity: 0.85 at 0.1 rad/s error, 0.37 at 0.25 rad/s
    (half the +-0.5 rad/s command range)."""
    air_time_target: float = 0.3
    """t* (s): target swing duration; a Go2 trot at 0.1-0.8 m/s swings for 0.25-0.35 s (Isaac Lab's Spot gait uses
    the same 0.3 s mode time)."""
    air_time_scale: float = 25.0
    """s (1/s^2): the air-time reward reaches zero at |t - t*| = 1/sqrt(s) = 0.2 s and is 0.75 at 0.1 s off."""
    foot_contact_force_cap: float = 10.0
    """F_c (N): the smallest foot force is rewarded up to here. The standing load is ~43 N per foot (17.4 kg robot),
    so capping at about a quarter of it rewards four firm contacts without rewarding leaning onto one foot."""
    base_height_target: float = NOMINAL_TRUNK_HEIGHT
    """h* (m): the trunk height of the default leg pose on flat ground, the pose the PD targets hold at zero action."""
    gait_sigma: float = 0.05
    """sigma (s^2) of the gait S and A terms (divided by sigma, not sigma^2, as printed). A pair fully out of step
    (both mismatches at the cap c_m^2 = 0.04 s^2) costs a factor exp(-1.6) = 0.2, so a settled pace, bound or stand
    (four such pairs) scores 0.002, while a trot whose diagonal feet lift 40 ms apart still averages 0.89. Isaac Lab's
    Spot gait reward uses 0.1, which leaves a settled pace at 0.04 of a trot; half of it separates the gaits better
    at our lower weight (0.5 against Spot's 10)."""
    gait_max_error: float = 0.2
    """c_m (s): cap of each time mismatch, so one foot stuck in stance or swing bounds the penalty instead of
    zeroing the term for the rest of the episode (Isaac Lab's Spot value, about one swing of a Go2 trot)."""
    foot_contact_threshold: float = 1.0
    """Foot force norm (N) above which a foot counts as in contact, for the timers and the privileged contact flags;
    well above solver noise, far below any load-bearing contact."""

    # ------------------------------------------------------------------ the paper's weights (reward table)
    weight_retention: float = 5.0
    weight_slip: float = -0.3
    weight_force_moderation: float = -0.005
    weight_ee_position_exp: float = 1.5
    weight_ee_position_l1: float = 1.0
    """Positive: the table's equation already carries the minus sign (-||e||_1); both are kept as printed."""
    weight_manip_action_rate: float = -0.002
    weight_manip_action_smoothness: float = -0.005
    weight_lin_vel: float = 1.5
    weight_yaw_rate: float = 1.5
    weight_vertical_velocity: float = -2.5
    weight_roll_pitch_rate: float = -0.2
    weight_leg_torque: float = -2.0e-5
    weight_leg_acceleration: float = -2.5e-7
    weight_feet_air_time: float = 0.4
    weight_feet_contact: float = 0.005
    weight_hip_deviation: float = -0.4
    weight_thigh_calf_deviation: float = -0.04
    weight_loco_action_rate: float = -0.01
    weight_loco_action_smoothness: float = -0.02
    weight_base_height: float = -5.0
    weight_base_orientation: float = -1.0
    weight_feet_gait: float = 0.5
