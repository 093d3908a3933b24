# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A matplotlib picture of the live view's scene (a tool of the CLI tier).

The same primitives (rip_live.scene) the node sends to Foxglove, drawn as 3D polygons, at
samples of a real recording.

    python -m rip_bringup.scene_figure BAG --at 0.5 1.2 8.0 -o scene.png
    python -m rip_bringup.scene_figure --scenario swing-up --at 0 1.2 1.6 6 -o scene.png

draws one panel per time (seconds after the first sample) with the q1, q2, reference q_d
and controller mode of that sample: from a bag, or from a headless scenario run
(rip_studies.scenarios, the same run as `rip scenario run NAME`).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from rip_live.scene import Geometry, Primitive, default_geometry, rotate, scene_primitives

SIDES = 24   # facets of a drawn cylinder


def _corners(p: Primitive, local: np.ndarray) -> np.ndarray:
    return np.array([rotate(p.orientation, tuple(v)) for v in local]) + np.array(p.position)


def polygons(p: Primitive) -> list[np.ndarray]:
    """Return the faces of a primitive in world coordinates."""
    sx, sy, sz = (0.5 * s for s in p.size)
    if p.kind == 'cube':
        c = _corners(p, np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy)
                                  for z in (-sz, sz)]))
        faces = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4),
                 (1, 3, 7, 5))
        return [c[list(f)] for f in faces]
    a = np.linspace(0.0, 2.0 * math.pi, SIDES, endpoint=False)
    ring = np.stack([sx * np.cos(a), sy * np.sin(a)], axis=1)
    bottom = _corners(p, np.column_stack([ring, np.full(SIDES, -sz)]))
    top = _corners(p, np.column_stack([ring, np.full(SIDES, sz)]))
    sides = [np.array([bottom[i], bottom[(i + 1) % SIDES], top[(i + 1) % SIDES], top[i]])
             for i in range(SIDES)]
    return sides + [bottom, top]


def draw(ax, primitives: list[Primitive], g: Geometry) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    for p in primitives:
        ax.add_collection3d(Poly3DCollection(polygons(p), facecolors=[p.colour],
                                             edgecolors=[(0, 0, 0, 0.15 * p.colour[3])],
                                             linewidths=0.3))
    reach = g.arm_length + g.pendulum_length
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    top = g.base_height + g.pendulum_length
    ax.set_zlim(0.0, top)
    ax.set_box_aspect((2 * reach, 2 * reach, top))
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.view_init(elev=18, azim=-55)


def render(states: list[tuple[float, float, float, float | None, str | None]], path: str,
           g: Geometry | None = None, title: str = '') -> None:
    """One panel per (t, q1, q2, q_d, mode)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    g = g or default_geometry()
    fig = plt.figure(figsize=(3.6 * len(states), 5.0))
    for i, (t, q1, q2, qd, mode) in enumerate(states):
        ax = fig.add_subplot(1, len(states), i + 1, projection='3d')
        draw(ax, scene_primitives(q1, q2, qd, mode, g), g)
        qd_text = '' if qd is None else f', q_d = {qd:.2f}'
        ax.set_title(f't = {t:.2f} s, {mode or "?"}\nq1 = {q1:.2f}, q2 = {q2:.2f} rad{qd_text}',
                     fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def states_from_bag(bag_path: str, times: list[float]):
    """(t, q1, q2, q_d, mode) at the samples nearest `times` (s after the first sample)."""
    from rip_bag.reader import BagReader
    from rip_studies.loop_topics import read_recording
    with BagReader(bag_path) as bag:
        rec = read_recording(bag)
    if not len(rec.stamp_ns):
        raise SystemExit(f'{bag_path}: no joint_states')
    t = (rec.stamp_ns - rec.stamp_ns[0]) * 1e-9
    out = []
    for want in times:
        k = int(np.argmin(np.abs(t - want)))
        log = rec.sample_log_ns[k]
        j = np.searchsorted(rec.reference_log_ns, log, side='right') - 1
        m = np.searchsorted(rec.mode_log_ns, log, side='right') - 1
        out.append((float(t[k]), float(rec.state[k, 0]), float(rec.state[k, 1]),
                    float(rec.reference[j, 0]) if j >= 0 else None,
                    rec.mode[m] if m >= 0 else None))
    return out


def states_from_scenario(name: str, times: list[float]):
    """(t, q1, q2, q_d, mode) of a headless scenario run at the samples nearest `times`."""
    from rip_controller.closed_loop import run_closed_loop
    from rip_msgs.names import MODES
    from rip_studies.scenarios import SCENARIOS
    series = run_closed_loop(SCENARIOS[name].setup).series
    out = []
    for want in times:
        k = int(np.argmin(np.abs(series['time'] - want)))
        out.append((float(series['time'][k]), float(series['q1'][k]), float(series['q2'][k]),
                    float(series['q_d'][k]), MODES[int(series['mode'][k])]))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument('bag', nargs='?')
    source.add_argument('--scenario', metavar='NAME')
    parser.add_argument('--at', type=float, nargs='+', default=[0.0, 1.0, 8.0], metavar='S')
    parser.add_argument('-o', '--output', required=True)
    parser.add_argument('--title', default='')
    args = parser.parse_args(argv)
    states = (states_from_scenario(args.scenario, args.at) if args.scenario
              else states_from_bag(args.bag, args.at))
    render(states, args.output, title=args.title)
    print(args.output)
    return 0


if __name__ == '__main__':
    sys.exit(main())
