"""Analysis on top of single runs: metrics, parameter sweeps and maps."""
