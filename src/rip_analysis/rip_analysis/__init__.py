# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_analysis: metrics, figures, sweep statistics and recorded runs' analysis (pure core)."""
