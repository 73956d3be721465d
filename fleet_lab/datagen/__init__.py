"""MultiPlan+-format data: the scenario generator (`fleet data generate`) and next-action chat
samples for fine-tuning (`fleet data sft`). Data tables: scenarios.yaml, phrasings.py, robots.py."""
