# Demo task: stand still holding the object (exercises every manager).
name: stand
id: TacLoco-Go2-WX250s-Stand-v0
