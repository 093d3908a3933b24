# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_studies: what is learnt from runs, headless or recorded.

`scenarios` (the paper's set-ups and their floors), `metrics` and `plots` (one series, one
figure), the robustness sweep in three steps: `sweep_plan` (conditions, seeded plant draws,
statistics), `sweep_runs` (one condition's set-up and runs), `sweep_engines` (a process pool
or a Dask cluster) and `sweep_plots`; `ident_compare` (identified against nominal models),
`loop_topics` and `recorded_run` (a bag's loop topics as a Recording, and its analysis) and
`rerun` (a recorded run replayed through the controller). No node: rclpy only to read
recorded parameter values.
"""
