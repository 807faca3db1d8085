# Without the force-moderation reward term.
name: tac_loco_no_force_reward
id: TacLoco-Go2-WX250s-NoForceReward-v0
