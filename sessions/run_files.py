"""The names of a run folder's files: what writing a run needs of the format, without the
reader (`runfolder`), which a `nudge sim` never imports."""

EVENTS_FILE = "events.jsonl"
TRACE_FILE = "trace.csv"
FIGURE_FILE = "figure.png"  # drawn by nudge.sessions.plots
