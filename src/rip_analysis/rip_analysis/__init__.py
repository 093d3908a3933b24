"""rip_analysis: metrics, figures, sweep statistics and recorded runs' analysis (pure core)."""
