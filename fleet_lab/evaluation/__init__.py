"""RPAS evaluation: metrics, MRED diagnosis with the world model, judges, runs, tables, charts.

metrics.py and diagnose.py are pure functions; scoring.py ties them together for one sample;
runner.py plays planners and keeps resumable run folders; tables.py and charts.py render.
"""
