"""rip_analysis: metrics and paper-style figures from closed-loop time series (pure core)."""
