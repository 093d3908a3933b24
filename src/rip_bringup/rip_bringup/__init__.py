"""rip_bringup: the `rip` command - node sets, parameter tools, scenarios, open-loop simulation."""
