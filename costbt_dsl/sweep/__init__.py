"""Weight sweeps: a grid of sim runs in parallel processes, summarised as CSV and a plot."""
