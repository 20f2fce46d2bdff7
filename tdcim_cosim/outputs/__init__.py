"""What a run leaves behind: tracking metrics, CSV and summary.json, plots, the report."""
