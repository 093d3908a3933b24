# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_scenarios: the paper's headless closed-loop scenarios, their floors and runs (pure core)."""
