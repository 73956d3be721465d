"""The observer process: records every mission event and the fleet's registry changes in SQLite
(store), and renders what was recorded (report: timelines, Gantt charts)."""
