# The full method: tactile + proprioception, grasp-stability rewards.
name: tac_loco
id: TacLoco-Go2-WX250s-Tactile-v0
