"""Engine comparisons: per-pair metrics, contact sheets and the HTML report."""
