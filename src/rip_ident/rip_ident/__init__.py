# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_ident: identify P1..P7 of your rig from recorded experiments (docs/how-to/identify.md)."""
