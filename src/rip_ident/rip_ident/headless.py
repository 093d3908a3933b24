"""The experiment on the simulated plant without ROS: rip_sim.PlantSimulator and its sensor
model in a loop with the same IdentExperiment the node runs, in the plant node's ordering
(sample k measured at t_k, the command then held over (t_k, t_k+1], and joint_states'
effort at sample k+1 reporting it)."""

from __future__ import annotations

import numpy as np

from rip_ident.experiment import ExperimentConfig, IdentExperiment
from rip_ident.recording import Recording
from rip_sim.params import PlantParams
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams

HANGING = (0.0, np.pi, 0.0, 0.0)


def run_experiment(plant: PlantParams, sensors: SensorParams,
                   config: ExperimentConfig | None = None, plant_dt: float = 0.001,
                   torque_limit: float = 1.0, initial_state=HANGING,
                   tail_s: float = 0.5) -> tuple[Recording, IdentExperiment, np.ndarray]:
    """Run the whole experiment; returns the recording, the finished experiment and the true
    states (n, 4) at the samples. `tail_s` of zero torque is recorded after the end."""
    sim = PlantSimulator(plant, sensors, initial_state, plant_dt)
    experiment = IdentExperiment(config)
    period = sim.period
    limit = experiment.config.nominal_duration + 60.0
    rows, truth = [], []
    applied = 0.0
    tail = None
    k = 0
    while True:
        t = k * period
        truth.append(sim.state)
        measured = sim.measure()
        rows.append((t, measured[0], measured[1], applied))
        u = experiment.step(t, measured)
        if experiment.done:
            tail = t if tail is None else tail
            if t - tail >= tail_s or t > limit:
                break
        applied = max(-torque_limit, min(torque_limit, u))
        sim.advance(applied)
        k += 1
    a = np.array(rows)
    rec = Recording(a[:, 0], a[:, 1], a[:, 2], a[:, 3], list(experiment.events), 'headless')
    return rec, experiment, np.array(truth)
