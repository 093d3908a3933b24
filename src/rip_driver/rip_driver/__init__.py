"""rip_driver package."""
