# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_bringup: the `rip` command - node sets, parameter tools, scenarios, open-loop simulation."""
