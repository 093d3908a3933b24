"""rip_analysis package."""
