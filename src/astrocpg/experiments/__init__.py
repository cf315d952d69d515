"""One module per experiment of the paper; each writes plots, tables and summary.json."""
