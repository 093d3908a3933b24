# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_studies: what is learnt from runs, headless or recorded.

`scenarios` (the paper's set-ups and their floors), `metrics` and `plots` (one series, one
figure), the robustness sweep: `sweep_axes` (its dimensions and the conditions they span),
`sweep_plan` (seeded plant draws, statistics), `sweep_runs` (the runs of its tasks),
`sweep_engines` (a process pool or a Dask cluster) and `sweep_plots`; `ident_compare`
(identified against nominal models), `loop_topics` and `recorded_run` (a bag's loop topics
as a Recording, and its analysis) and `rerun` (a recorded run replayed through the
controller). No node: rclpy only to read recorded parameter values.
"""
