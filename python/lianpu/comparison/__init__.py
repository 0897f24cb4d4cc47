"""FFD against bitmap warping: the baselines, the metrics, the sweep and its figures."""
