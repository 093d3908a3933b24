"""rip_bag package."""
