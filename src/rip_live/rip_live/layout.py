# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The Foxglove layout shipped with rip (layouts/rip.json, installed under share/rip_live/layouts).

Built here with foxglove-sdk's layout types from the names in rip_msgs, so it can only name
topics the stack has.

One layout for both sources: the plots use the ROS topics' own names and fields
(/rip/joint_states.position[1], /rip/controller/y.data, ...), which the live view's JSON
channels mirror and a bag opened in Foxglove carries as recorded; the 3D panel shows the live
view's scene (/rip/live/scene), present with `rip launch ... --live` and `rip bag play BAG
--live`. Regenerate after a change of names:

    python -m rip_live.layout > src/rip_live/layouts/rip.json
"""

from __future__ import annotations

import json

import foxglove.layouts as fl

from rip_live.scene import default_geometry
from rip_msgs import names

q = names.qualified


def _plot(title: str, series: list[tuple[str, str]]) -> fl.PlotPanel:
    return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=[
        fl.PlotSeries(value=path, label=label, enabled=True, timestamp_method='receiveTime')
        for path, label in series]))


def build_layout() -> fl.Layout:
    js = q(names.JOINT_STATES)
    diag = {d: q(names.diagnostic_topic(d)) + '.data' for d in names.DIAGNOSTICS}
    scene_topic = {q(names.LIVE_SCENE): fl.BaseRendererSceneUpdateTopicSettings(visible=True)}
    scene = fl.ThreeDeePanel(title='rig (arm, pendulum coloured by mode, ghost arm = q_d)',
                             config=fl.ThreeDeeConfig(
                                 follow_tf='world', topics=scene_topic,
                                 camera_state=fl.ThreeDeeCameraState(
                                     distance=2.2, perspective=True, phi=70.0,
                                     target=(0.0, 0.0, default_geometry().base_height))))
    mode = fl.IndicatorPanel(title='controller mode', config=fl.IndicatorConfig(
        path=q(names.MODE) + '.data', style='background', fallback_label='no mode yet',
        rules=[fl.IndicatorRule(raw_value=m, operator='=', color=c, label=m)
               for m, c in names.MODE_COLOURS.items()]))
    plots = [
        _plot('angles [rad]', [(js + '.position[0]', 'q1 arm'),
                               (js + '.position[1]', 'q2 pendulum'),
                               (q(names.REFERENCE) + '.positions[0]', 'q_d')]),
        _plot('torque [N m]', [(q(names.TORQUE_CMD) + '.data', 'commanded u'),
                               (js + '.effort[0]', 'applied')]),
        _plot('errors', [(diag['y'], 'y [rad/s]'), (diag['e1'], 'e1 [rad]'),
                         (diag['e2'], 'e2 [rad]')]),
        _plot('estimates', [(diag['F_hat'], 'F_hat [rad/s^2]'),
                            (diag['G_hat'], 'G_hat [rad/(s^2 N m)]')]),
        _plot('weight norms', [(diag['Wf_norm'], '|W_f|'), (diag['Wg_norm'], '|W_g|')]),
    ]
    left = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(proportion=5, content=scene), fl.SplitItem(proportion=1, content=mode),
        fl.SplitItem(proportion=3, content=fl.ParametersPanel(title='tuning (--live-params)'))])
    right = fl.SplitContainer(direction='column',
                              items=[fl.SplitItem(content=p) for p in plots])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=1, content=left), fl.SplitItem(proportion=1, content=right)]))


def layout_text() -> str:
    """Return the layout as the shipped file holds it (indented JSON, newline at the end)."""
    return json.dumps(json.loads(build_layout().to_json()), indent=2) + '\n'


if __name__ == '__main__':
    print(layout_text(), end='')
