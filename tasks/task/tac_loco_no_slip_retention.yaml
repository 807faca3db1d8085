# Without the slip and retention reward terms.
name: tac_loco_no_slip_retention
id: TacLoco-Go2-WX250s-NoSlipRetention-v0
