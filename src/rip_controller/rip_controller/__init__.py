"""rip_controller package."""
