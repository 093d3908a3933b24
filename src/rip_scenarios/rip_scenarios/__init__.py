"""rip_scenarios: the paper's headless closed-loop scenarios, their floors and runs (pure core)."""
