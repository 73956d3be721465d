"""The planner process: mission service (service), the planning loop (loop), dispatch to robots
(dispatch), the world model (world), backends by name (backends: symbolic, llm)."""
