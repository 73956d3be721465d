"""Offline work: MultiPlan+ I/O (multiplan), validation (validate), RPAS evaluation (evaluation),
data generation and SFT samples (datagen), fine-tuning (training). Runs planners through
fleet_planner; nothing here runs in a live fleet."""
