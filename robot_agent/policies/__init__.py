"""Learned and model-based policies of the robot agent.

`features` (the observation/action layout shared by recording and execution), `record`
(demonstrations from the scripted controllers), `dataset` (LeRobotDataset writing), `act_train`
(lerobot ACT training), `lerobot_runner` (any saved lerobot policy, closed loop), `gait`,
`locomotion` (legged and wheeled locomotion). torch and lerobot load only inside the modules that
need them, so the agent installs without the [policy] extra.
"""
