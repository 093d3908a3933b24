# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip ident compare`: the identified P against the paper's nominal P in the controller.

Every run is the swing-up scenario under the rig's conditions as the robustness sweep sets
them (rip_studies.sweep_axes): start hanging, 4000-count encoders with velocities differenced
from the counts (30 Hz low-pass from 250 Hz on, unfiltered below), control at `rate_hz` with
`delay_samples` of delay, u_max 1 N m, then q_d = 0.5 sin(0.5 t); 30 s, scored for
t >= 10 s (the swing-up and the catch must be done by then and the pendulum held after).
The same plant, sensor noise and controller run twice (or more), differing only in the
controller's model.P1..P7 and the catch and fall angles that model admits
(rip_ident.paramfile.region_angles; the nominal P keep the defaults), each with the online
plant model on and off (`online_model`).

Two uses:
- a params file of `rip ident fit` (FILE): its plant P (the twin) against the paper's P and
  its own model.P*; the file's other controller parameters (gains, law, u_max) in both runs;
- a plant class (`--class`): seeded draws around a centre plant, each identified from the
  headless experiment (rip_ident.headless, rig sensors at 250 Hz, the same fit as
  `rip ident fit`), then run with the nominal P, the identified P and, with --true-model,
  the draw's true P (what identification can give at best).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from rip_controller.closed_loop import run_closed_loop
from rip_controller.gains import ControllerParams
from rip_controller.supervisor import Mode
from rip_model.params import PlantParams
from rip_sim.sensors import rig_velocity_cutoff_hz
from rip_studies.errors import StudyInputError
from rip_studies.metrics import BALANCE, closed_loop_metrics
from rip_studies.scenarios import SCENARIOS, apply_overrides
from rip_studies.sweep_plan import draw_plant, percentile, sensor_seed

DURATION_S = 30.0
SCORE_FROM_S = 10.0
FREQUENCY = 0.5               # rad/s of the tracked 0.5 sin(0.5 t)
IDENT_RATE_HZ = 250.0         # sample rate of the class study's experiments
NOMINAL = PlantParams()
# Controller parameters the run sets (condition, online model, the model's angles), never
# taken from a file.
CONDITION_KEYS = ('control_rate', 'delay_samples', 'online_model', 'catch_angle', 'fall_angle')


def _heavy_pendulum() -> dict[str, float]:
    """
    Return the factors of a pendulum of twice the mass, its shape kept.

    P2..P5 x 2 and the arm's share m l_a^2 = P3^2 / P2 of P1 doubled.
    """
    p = NOMINAL
    return {'P1': 1.0 + p.P3 ** 2 / p.P2 / p.P1, 'P2': 2.0, 'P3': 2.0, 'P4': 2.0, 'P5': 2.0}


@dataclass(frozen=True)
class PlantClass:
    name: str
    description: str
    scale: dict            # factor per P of the paper's plant: the class's centre [1]
    spread: float          # draw i scales each P of the centre by [1 - spread, 1 + spread]

    def centre(self) -> PlantParams:
        return NOMINAL.with_values(**{k: getattr(NOMINAL, k) * f for k, f in self.scale.items()})

    def draw(self, seed: int, index: int) -> PlantParams:
        """Draw `index`: the robustness sweep's draw around the centre (same seeding)."""
        return draw_plant(self.centre(), self.spread, seed, index).plant


PLANT_CLASSES = {c.name: c for c in (
    PlantClass('paper-30', "the paper's plant, each P x [0.7, 1.3] (the sweep's draws)", {}, 0.3),
    PlantClass('paper-50', "the paper's plant, each P x [0.5, 1.5]", {}, 0.5),
    PlantClass('heavy-pendulum', 'pendulum mass x 2 (P2..P5 x 2, P1 + m l_a^2), then each P '
               'x [0.8, 1.2]', _heavy_pendulum(), 0.2),
    PlantClass('heavy-arm', 'arm inertia x 2 (P1 x 2: a longer or heavier arm, a geared rotor), '
               'then each P x [0.8, 1.2]', {'P1': 2.0}, 0.2),
)}


@dataclass(frozen=True)
class ControlLoop:
    """The loop every run of a comparison shares: its rate and its delay."""

    rate_hz: float = 100.0
    delay_samples: int = 1


@dataclass(frozen=True)
class Run:
    """One closed-loop run: the plant, the controller's model and the rest."""

    draw: int
    model_name: str               # 'nominal', 'identified' or 'true'
    online_model: bool
    plant: PlantParams
    model: dict[str, float]
    condition: ControlLoop
    noise_seed: int
    controller: dict              # further controller parameters (a file's gains)


def model_angles(model: dict[str, float], controller: dict | None = None) -> dict[str, float]:
    """
    Return the catch and fall angles the controller runs `model` with.

    Its defaults (or the file's), moved inside the model's region G < 0 when they do not fit
    (as `rip ident fit` writes them).
    """
    from rip_ident.paramfile import region_angles
    defaults = ControllerParams()
    given = controller or {}
    catch = given.get('catch_angle', defaults.catch_angle)
    fall = given.get('fall_angle', defaults.fall_angle)
    return region_angles(model, catch, fall) or {'catch_angle': catch, 'fall_angle': fall}


def run_setup(run: Run):
    c = run.condition
    overrides = {**run.controller, 'sample_rate': float(c.rate_hz),
                 'delay_samples': c.delay_samples, 'frequency': FREQUENCY, 'seed': run.noise_seed,
                 'velocity_cutoff_hz': rig_velocity_cutoff_hz(c.rate_hz),
                 'online_model': run.online_model,
                 **run.plant.as_dict(), **{f'model.{k}': v for k, v in run.model.items()},
                 **model_angles(run.model, run.controller)}
    return replace(apply_overrides(SCENARIOS['swing-up'].setup, overrides), duration=DURATION_S)


@dataclass(frozen=True)
class ComparisonRun:
    """
    One run of a comparison: which model the controller had and what the run gave.

    caught: the mode reached BALANCE at all; falls: catches the supervisor called a fall; safe:
    the run went SAFE; max_abs_q1_rad over the whole run; the other metrics as
    rip_studies.metrics.RunMetrics defines them.
    """

    draw: int
    model: str                   # 'nominal', 'identified' or 'true'
    online_model: bool
    balanced: bool
    caught: bool
    swing_up_time_s: float | None
    rms_e1_rad: float | None
    max_abs_q1_rad: float
    max_abs_q2_rad: float | None
    saturation_fraction: float | None
    falls: int
    safe: bool
    fall_angle_rad: float
    wall_time_s: float


def run_one(run: Run) -> ComparisonRun:
    """Run one closed loop of the comparison and return its record."""
    start = time.perf_counter()
    setup = run_setup(run)
    closed = run_closed_loop(setup)
    m = closed_loop_metrics(closed, SCORE_FROM_S)
    mode = np.asarray(closed.series['mode'])
    return ComparisonRun(
        draw=run.draw, model=run.model_name, online_model=run.online_model,
        balanced=m.balanced, caught=bool(np.any(mode == BALANCE)),
        swing_up_time_s=m.swing_up_time_s, rms_e1_rad=m.rms_e1_rad,
        max_abs_q1_rad=float(np.max(np.abs(closed.series['q1']))),
        max_abs_q2_rad=m.max_abs_q2_rad, saturation_fraction=m.saturation_fraction,
        falls=sum(tr.fell for tr in closed.transitions),
        safe=any(tr.target is Mode.SAFE for tr in closed.transitions),
        fall_angle_rad=setup.controller.fall_angle, wall_time_s=time.perf_counter() - start)


def identify_draw(args: tuple[PlantParams, int]) -> dict:
    """Run the headless experiment and the fit on `plant`: {'P': ...} or {'error': ...}."""
    from rip_ident.errors import IdentError
    from rip_ident.fit import identify
    from rip_ident.headless import run_experiment
    from rip_ident.trials import trial_sensors
    plant, seed = args
    try:
        rec, _, _ = run_experiment(plant, trial_sensors(IDENT_RATE_HZ, seed))
        return {'P': identify([rec]).P}
    except IdentError as exc:
        return {'error': str(exc)}


def _map(fn, items: list, workers: int) -> list:
    if workers <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context
    with ProcessPoolExecutor(max_workers=min(workers, len(items)),
                             mp_context=get_context('spawn')) as pool:
        return list(pool.map(fn, items, chunksize=max(1, len(items) // (4 * workers))))


def summarize(rows: list[ComparisonRun]) -> list[dict]:
    """Per (model, online_model): counts and percentiles (e1 over the balanced runs)."""
    out = []
    for key in sorted({(r.model, r.online_model) for r in rows},
                      key=lambda k: (('nominal', 'identified', 'true').index(k[0]), not k[1])):
        rs = [r for r in rows if (r.model, r.online_model) == key]
        held = [r for r in rs if r.balanced]
        swing = [r.swing_up_time_s for r in rs if r.swing_up_time_s is not None]
        e1 = [r.rms_e1_rad for r in held]
        out.append({
            'model': key[0], 'online_model': key[1], 'runs': len(rs), 'balanced': len(held),
            'never_caught': sum(not r.caught for r in rs),
            'falls': sum(r.falls for r in rs), 'safe': sum(r.safe for r in rs),
            'swing_up_time_p50_s': percentile(swing, 50),
            'swing_up_time_p95_s': percentile(swing, 95),
            'rms_e1_p50_rad': percentile(e1, 50), 'rms_e1_p95_rad': percentile(e1, 95),
            'max_abs_q1_p95_rad': percentile([r.max_abs_q1_rad for r in rs], 95),
            'saturation_p50': percentile([r.saturation_fraction for r in held], 50),
            'not_balanced_draws': [r.draw for r in rs if not r.balanced]})
    return out


def paired(rows: list[ComparisonRun], against: str = 'identified') -> dict:
    """
    Return, per online_model, the draws rescued and lost.

    Rescued: `against` balances them and the nominal P do not; lost: the reverse.
    """
    out = {}
    for online in sorted({r.online_model for r in rows}, reverse=True):
        by = {(r.model, r.draw): r.balanced for r in rows if r.online_model == online}
        draws = sorted({d for (m, d) in by if m == 'nominal'})
        out[online] = {
            'rescued': [d for d in draws if by.get((against, d)) and not by[('nominal', d)]],
            'lost': [d for d in draws if by[('nominal', d)] and by.get((against, d)) is False]}
    return out


def compare_class(cls: PlantClass, draws: int, seed: int, condition: ControlLoop,
                  online: tuple[bool, ...], with_true: bool, workers: int) -> dict:
    start = time.perf_counter()
    plants = [cls.draw(seed, i) for i in range(draws)]
    fits = _map(identify_draw, [(p, sensor_seed(seed, i)) for i, p in enumerate(plants)], workers)
    runs = []
    for i, (plant, fit) in enumerate(zip(plants, fits)):
        models = {'nominal': NOMINAL.as_dict()}
        if 'P' in fit:
            models['identified'] = fit['P']
        if with_true:
            models['true'] = plant.as_dict()
        runs += [Run(i, name, o, plant, model, condition, sensor_seed(seed, i), {})
                 for name, model in models.items() for o in online]
    rows = _map(run_one, runs, workers)
    errors = {n: max(abs(f['P'][n] / getattr(p, n) - 1.0)
                     for p, f in zip(plants, fits) if 'P' in f)
              for n in NOMINAL.as_dict()} if any('P' in f for f in fits) else {}
    return {'class': cls.name, 'description': cls.description, 'draws': draws, 'seed': seed,
            'rate_hz': condition.rate_hz, 'delay_samples': condition.delay_samples,
            'identification_failed': [i for i, f in enumerate(fits) if 'error' in f],
            'worst_identification_error': errors, 'summary': summarize(rows),
            'paired': paired(rows), 'runs': [asdict(r) for r in rows],
            'wall_time_s': time.perf_counter() - start}


def compare_file(doc: dict, condition: ControlLoop, online: tuple[bool, ...], seed: int) -> dict:
    """`doc` (a params file): its twin with the paper's P and with its own model.P*."""
    from rip_ident.paramfile import CONTROLLER_KEY, PLANT_KEY, controller_values
    plant_values = ((doc.get(PLANT_KEY) or {}).get('ros__parameters') or {})
    section = ((doc.get(CONTROLLER_KEY) or {}).get('ros__parameters') or {})
    names = list(NOMINAL.as_dict())
    values = controller_values(section)
    missing = [n for n in names if n not in plant_values or f'model.{n}' not in values]
    if missing:
        raise StudyInputError(f'the file has no {PLANT_KEY} {missing[0]} or no '
                              f'{CONTROLLER_KEY} model.{missing[0]}: not a file of '
                              '`rip ident fit`')
    plant = PlantParams(**{n: float(plant_values[n]) for n in names})
    identified = {n: float(values[f'model.{n}']) for n in names}
    gains = {k: v for k, v in values.items()
             if not k.startswith('model.') and k not in CONDITION_KEYS}
    file_angles = {k: values[k] for k in ('catch_angle', 'fall_angle') if k in values}
    start = time.perf_counter()
    rows = [run_one(Run(0, name, o, plant, model, condition, seed,
                        {**gains, **(file_angles if name == 'identified' else {})}))
            for name, model in (('nominal', NOMINAL.as_dict()), ('identified', identified))
            for o in online]
    return {'plant': plant.as_dict(), 'identified': identified, 'rate_hz': condition.rate_hz,
            'delay_samples': condition.delay_samples, 'summary': summarize(rows),
            'paired': paired(rows), 'runs': [asdict(r) for r in rows],
            'wall_time_s': time.perf_counter() - start}


def fmt(value, digits: int = 3) -> str:
    if value is None:
        return '-'
    if isinstance(value, float):
        return f'{value:.{digits}g}' if math.isfinite(value) else str(value)
    return str(value)
