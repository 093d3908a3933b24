# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_driver's pure core: encoders, motor model, safety layer, sample clock, sim backend.

Expected values are computed by hand from the formulas in each module's docstring.
"""

import math

import pytest

from rip_core.velocity import VelocityEstimator
from rip_driver.backends import make_daq
from rip_driver.daq import DaqConfig
from rip_driver.driver_loop import DriverLoop
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import DaqIOError, DriverParameterError, SimulatedDaqFault
from rip_driver.safety import (BRAKING_FAULT, DISABLED_FAULT, REST_SPEED, Output, SafetyLayer,
                               SafetyLimits)
from rip_driver.sample_clock import (EmulatedCardClock, HardwareSampleClock, PeriodStatistics,
                                     SampleClock)
from rip_driver.sim_daq import SimOptions, SimulatedDaq
from rip_model.dynamics import accelerations
from rip_model.encoder import angle_to_counts
from rip_model.errors import ParameterError
from rip_model.motor import MotorParams, torque_for_voltage, voltage_for_torque
from rip_model.params import PlantParams

# --- encoders ---------------------------------------------------------------------------


@pytest.mark.parametrize('counts, initial, direction, angle', [
    (0, 0.0, 1, 0.0),                 # the arm reads 0 at start
    (1000, 0.0, 1, math.pi / 2),      # 1000 of 4000 X4 counts: a quarter turn
    (-4000, 0.0, 1, -2 * math.pi),    # a full turn back, unwrapped
    (1, 0.0, 1, 2 * math.pi / 4000),  # one count = 1.571 mrad
    (0, math.pi, 1, math.pi),         # the hanging pendulum reads pi at start
    (-2000, math.pi, 1, 0.0),         # half a turn up: upright
    (1000, 0.0, -1, -math.pi / 2),    # a reversed encoder
])
def test_counts_to_angle_hand_values(counts, initial, direction, angle):
    enc = EncoderChannel(pulses_per_rev=1000, initial_angle=initial, direction=direction)
    assert enc.counts_per_rev == 4000
    assert enc.angle(counts) == pytest.approx(angle, abs=1e-12)


@pytest.mark.parametrize('angle', [0.0, 0.001, 1.0, -2.5, 3 * math.pi])
def test_angle_to_counts_to_angle_is_within_one_count(angle):
    enc = EncoderChannel(pulses_per_rev=1000)
    back = enc.angle(angle_to_counts(angle, enc.counts_per_rev))
    assert 0.0 <= angle - back < 2 * math.pi / 4000 + 1e-12


@pytest.mark.parametrize('kwargs', [dict(pulses_per_rev=0), dict(pulses_per_rev=2.5),
                                    dict(direction=0), dict(initial_angle=math.nan)])
def test_bad_encoder_parameters(kwargs):
    with pytest.raises(DriverParameterError):
        EncoderChannel(**kwargs)


# --- motor model ------------------------------------------------------------------------

# Round numbers: Kt = Ke = 0.1, R = 2 ohm, gear 5, amplifier 2 V/V.
ROUND_MOTOR = MotorParams(torque_constant=0.1, back_emf_constant=0.1, armature_resistance=2.0,
                          gear_ratio=5.0, amplifier_gain=2.0)


def test_torque_to_voltage_hand_value():
    # tau = 1 N m -> i = 1 / (5 * 0.1) = 2 A; at q1' = 2 rad/s the back-EMF is 0.1 * 5 * 2 = 1 V;
    # armature 2 * 2 + 1 = 5 V -> DAQ 5 / 2 = 2.5 V.
    assert voltage_for_torque(ROUND_MOTOR, 1.0, 2.0) == pytest.approx(2.5)
    assert torque_for_voltage(ROUND_MOTOR, 2.5, 2.0) == pytest.approx(1.0)
    # at standstill the same torque needs 4 V / 2 = 2 V
    assert voltage_for_torque(ROUND_MOTOR, 1.0, 0.0) == pytest.approx(2.0)
    # 0 V at 2 rad/s: i = -1 V / 2 ohm = -0.5 A -> tau = 5 * 0.1 * -0.5 = -0.25 N m of braking
    assert torque_for_voltage(ROUND_MOTOR, 0.0, 2.0) == pytest.approx(-0.25)
    assert ROUND_MOTOR.back_emf_damping == pytest.approx(0.125)


@pytest.mark.parametrize('torque, velocity', [(0.3, 0.0), (-0.7, 5.0), (0.0, -12.0), (1e-3, 40.0)])
def test_torque_voltage_torque_round_trip_default_motor(torque, velocity):
    motor = MotorParams()
    assert torque_for_voltage(motor, voltage_for_torque(motor, torque, velocity),
                              velocity) == pytest.approx(torque, abs=1e-12)


def test_default_motor_matches_the_rated_point():
    # 27 V, 2000 rpm, 70 W out at ~70 % efficiency (3.7 A): DAQ 27 / 2.4 V at rated speed
    # gives about the rated torque 70 W / 209.4 rad/s.
    motor = MotorParams()
    rated_speed = 2000 * 2 * math.pi / 60
    assert torque_for_voltage(motor, 27.0 / 2.4, rated_speed) == pytest.approx(
        70.0 / rated_speed, rel=0.03)


def test_bad_motor_parameter():
    with pytest.raises(ParameterError, match='armature_resistance'):
        MotorParams(armature_resistance=0.0)


# --- safety layer -----------------------------------------------------------------------

MOTOR = MotorParams()
STALL_GAIN = MOTOR.gear_ratio * MOTOR.torque_constant * MOTOR.amplifier_gain \
    / MOTOR.armature_resistance   # N m per DAQ volt at standstill: 0.0982


def layer(motor_polarity: int = 1, **limits):
    """A safety layer that lets commands through (the driver active)."""
    s = SafetyLayer(SafetyLimits(**limits), MOTOR, motor_polarity)
    s.enable()
    return s


def test_command_is_applied_through_the_motor_model():
    s = layer()
    s.command(0.5, now_s=0.0)
    out = s.output(0.001, arm_angle=0.0, arm_velocity=3.0)
    assert out.fault == ''
    assert out.torque == 0.5
    assert out.volts == pytest.approx(voltage_for_torque(MOTOR, 0.5, 3.0))


def test_torque_limit_then_voltage_limit():
    s = layer(torque_limit=0.8, voltage_limit=5.0)
    s.command(2.0, 0.0)
    out = s.output(0.001, 0.0, 0.0)
    # 0.8 N m would need 0.8 / 0.0982 = 8.15 V: clamped to 5 V, which gives 5 * 0.0982 N m
    assert 0.8 / STALL_GAIN == pytest.approx(8.148, abs=1e-3)
    assert out.volts == 5.0
    assert out.torque == pytest.approx(5.0 * STALL_GAIN)
    s.set_limits(SafetyLimits(torque_limit=0.3, voltage_limit=5.0))
    assert s.output(0.002, 0.0, 0.0).torque == 0.3


def test_torque_flows_only_while_enabled_and_a_disable_brakes_the_arm_to_rest():
    s = SafetyLayer(SafetyLimits(brake_damping=0.2, brake_timeout=1.0, torque_limit=0.5), MOTOR)
    assert s.command(0.3, 0.0) == ''                    # not enabled: ignored
    assert s.output(0.001, 0.0, 2.0) == Output(0.0, 0.0, DISABLED_FAULT)
    s.disable(0.002)                                    # never enabled: nothing to brake
    assert not s.braking and s.output(0.003, 0.0, 2.0).fault == DISABLED_FAULT
    s.enable()
    assert s.output(0.004, 0.0, 2.0).volts == 0.0       # the command before enable is gone
    s.command(0.3, 0.005)
    assert s.output(0.006, 0.0, 2.0).torque == 0.3
    s.disable(1.0)
    s.command(0.3, 1.001)                               # ignored while braking
    out = s.output(1.002, 0.0, 2.0)                     # -0.2 * 2.0 N m against the motion
    assert out.fault == BRAKING_FAULT and out.torque == pytest.approx(-0.4)
    assert out.volts == pytest.approx(voltage_for_torque(MOTOR, -0.4, 2.0))
    assert s.output(1.003, 0.0, -5.0).torque == 0.5     # clamped to the torque limit
    assert s.output(1.004, 0.0, 0.5 * REST_SPEED) == Output(0.0, 0.0, DISABLED_FAULT)
    assert not s.braking and s.output(1.005, 0.0, 3.0).torque == 0.0   # at rest: done
    s.enable()
    s.disable(2.0)
    assert s.output(2.5, 0.0, 3.0).fault == BRAKING_FAULT
    assert s.output(3.0, 0.0, 3.0).fault == DISABLED_FAULT   # brake_timeout ends it
    s.enable()
    s.disable(4.0)
    assert s.output(4.001, 3.5, 3.0).torque == 0.0      # beyond the soft limit: latched, 0 V
    assert s.latched_fault and not s.braking


def test_motor_polarity_reverses_the_voltage_only():
    s = layer(motor_polarity=-1)
    s.command(0.2, 0.0)
    out = s.output(0.001, 0.0, 0.0)
    assert out.volts == pytest.approx(-0.2 / STALL_GAIN)
    assert out.torque == 0.2


def test_watchdog_zeroes_after_the_timeout():
    s = layer(watchdog_timeout=0.02)
    assert s.output(0.0, 0.0, 0.0).fault.startswith('watchdog')   # nothing received yet
    s.command(0.4, now_s=1.0)
    assert s.output(1.0199, 0.0, 0.0).torque == 0.4
    out = s.output(1.0201, 0.0, 1.0)
    assert (out.volts, out.torque) == (0.0, 0.0)
    assert 'no torque command within 20 ms' in out.fault


def test_non_finite_command_zeroes_until_a_finite_one():
    s = layer()
    s.command(0.4, 0.0)
    fault = s.command(math.nan, 0.001)
    assert 'non-finite' in fault
    out = s.output(0.002, 0.0, 0.0)
    assert (out.volts, out.torque, out.fault) == (0.0, 0.0, fault)
    assert s.command(0.1, 0.003) == ''
    assert s.output(0.004, 0.0, 0.0).torque == 0.1


def test_arm_soft_limit_latches_until_reset_inside():
    s = layer(arm_soft_limit=1.0)
    s.command(0.3, 0.0)
    out = s.output(0.001, arm_angle=-1.01, arm_velocity=-2.0)
    assert (out.volts, out.torque) == (0.0, 0.0)
    assert 'arm soft limit' in out.fault and s.latched_fault == out.fault
    s.command(0.3, 0.002)
    assert s.output(0.003, arm_angle=0.5, arm_velocity=0.0).volts == 0.0   # still latched
    ok, message = s.reset(arm_angle=-1.2)
    assert not ok and 'still beyond' in message
    ok, message = s.reset(arm_angle=0.9)
    assert ok and 'cleared' in message
    # the command was forgotten with the fault: 0 V until the next torque_cmd
    assert s.output(0.004, 0.9, 0.0).fault.startswith('watchdog')
    s.command(0.3, 0.005)
    assert s.output(0.006, 0.9, 0.0).torque == 0.3


@pytest.mark.parametrize('limits, match', [
    (dict(watchdog_timeout=0.051), 'at most 0.05'),
    (dict(torque_limit=0.0), 'torque_limit'),
    (dict(voltage_limit=math.inf), 'voltage_limit'),
    (dict(arm_soft_limit=math.nan), 'arm_soft_limit'),
])
def test_bad_limits(limits, match):
    with pytest.raises(DriverParameterError, match=match):
        SafetyLimits(**limits)


# --- sample clock -----------------------------------------------------------------------

class FakeTime:
    def __init__(self):
        self.ns = 0

    def now(self):
        return self.ns

    def sleep(self, seconds):
        self.ns += round(seconds * 1e9)


def test_sample_clock_sleeps_to_absolute_instants_and_counts_late_cycles():
    t = FakeTime()
    clock = SampleClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    first = clock.wait()
    assert (first.index, first.late) == (0, False)
    t.ns += 1_000_000                       # a 1 ms cycle
    tick = clock.wait()
    assert (tick.index, tick.deadline_ns, tick.woke_ns, tick.late) == (1, 10_000_000, 10_000_000,
                                                                        False)
    t.ns += 25_000_000                      # a 25 ms cycle: t = 35 ms, instants 20 and 30 passed
    tick = clock.wait()
    assert (tick.index, tick.deadline_ns, tick.late, tick.missed) == (3, 30_000_000, True, 1)
    assert tick.woke_ns == 35_000_000       # a late cycle runs at once
    tick = clock.wait()
    assert (tick.index, tick.woke_ns, tick.late) == (4, 40_000_000, False)
    assert (clock.late_cycles, clock.missed_samples) == (1, 1)


def test_emulated_card_clock_waits_for_the_next_edge_even_when_late():
    t = FakeTime()
    wait = EmulatedCardClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    assert wait() is False and t.ns == 0          # starts the clock: edge 0 is now
    t.ns += 1_000_000
    assert wait() is False and t.ns == 10_000_000
    t.ns += 15_000_000                            # overran past edge 20 ms
    assert wait() is True and t.ns == 30_000_000  # late, and on the next edge, not at once
    assert wait() is False and t.ns == 40_000_000


def test_hardware_clock_estimates_edges_from_wake_ups_and_counts_late_cycles():
    t = FakeTime()
    edges = EmulatedCardClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    latency = iter([300_000, 50_000, 200_000, 0, 100_000, 0])

    def wait_with_latency():                      # the host wakes up after the edge
        late = edges()
        t.ns += next(latency)
        return late
    clock = HardwareSampleClock(0.010, wait_with_latency, now_ns=t.now, warmup_edges=0)
    def fields(tick):
        return tick.index, tick.deadline_ns, tick.woke_ns
    ticks = [clock.wait()]
    assert fields(ticks[0]) == (0, 300_000, 300_000)   # the first wake-up: the estimate
    ticks.append(clock.wait())                    # woke 50 us after edge 10 ms: estimate
    assert fields(ticks[1]) == (1, 10_050_000, 10_050_000)
    ticks.append(clock.wait())                    # woke 200 us late: the estimate keeps on
    assert fields(ticks[2]) == (2, 20_050_000 + 2_000, 20_200_000)   # 200 ppm of drift
    t.ns += 15_000_000                            # this cycle overran: one edge missed
    ticks.append(clock.wait())
    assert (ticks[3].index, ticks[3].late, ticks[3].missed) == (4, True, 1)
    assert ticks[3].deadline_ns == 40_000_000     # woke right on it
    assert not clock.cycle_over(ticks[3])
    t.ns = 50_000_000
    assert clock.cycle_over(ticks[3])
    latency = iter([7_000_000])    # overran into edge 50 ms; woke 0.7 T after edge 60 ms
    ticks.append(clock.wait())
    assert (ticks[4].index, ticks[4].missed) == (6, 1)    # rounding would say 7 and 2
    assert ticks[4].deadline_ns == 40_000_000 + round(20_000_000 * 1.0002)   # not the wake-up
    assert (clock.late_cycles, clock.missed_samples, clock.timing) == (2, 2, 'hardware')


def test_hardware_clock_warms_up_before_sample_0():
    t = FakeTime()
    edges = EmulatedCardClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    latency = iter([3_000_000, 50_000, 20_000_000, 60_000, 0])

    def wait_with_latency():
        late = edges()
        t.ns += next(latency)
        return late
    clock = HardwareSampleClock(0.010, wait_with_latency, now_ns=t.now)
    # edge 0 woken 3 ms after it, edge 10 ms 50 us after, edge 20 ms 20 ms after (a stall:
    # edges 30 and 40 ms missed), edge 50 ms 60 us after: sample 0 is edge 50 ms, on the best
    # wake-up (50 us) and three periods of drift allowance, not 3 ms after it
    tick = clock.wait()
    assert (tick.index, tick.late, tick.deadline_ns) == (0, False, 50_058_000)
    assert (clock.late_cycles, clock.missed_samples) == (0, 0)   # the warm-up counts nothing
    tick = clock.wait()
    assert (tick.index, tick.deadline_ns, tick.woke_ns) == (1, 60_000_000, 60_000_000)


def test_a_late_wake_up_near_the_next_edge_never_times_its_cycle_from_the_wake_up():
    t = FakeTime()
    edges = EmulatedCardClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    latency = iter([0, 0, 9_000_000, 0])

    def wait_with_latency():
        late = edges()
        t.ns += next(latency)
        return late
    clock = HardwareSampleClock(0.010, wait_with_latency, now_ns=t.now, warmup_edges=0)
    clock.wait()
    clock.wait()                                  # edge 10 ms, woke on it
    t.ns += 15_000_000                            # overran past edge 20 ms
    tick = clock.wait()        # returned on edge 30 ms, the host woke 0.9 T later: 39 ms
    assert (tick.late, tick.woke_ns) == (True, 39_000_000)
    # floor(2.9 + 1/4) would count edge 40 ms, ahead of the wake-up: the cycle is timed from
    # the edge before, 30 ms, the one the encoders were latched on; it ends at the next edge
    assert (tick.index, tick.missed) == (3, 1)
    assert tick.deadline_ns == 10_000_000 + 2 * 10_002_000
    t.ns = 39_900_000                             # 100 us before the next edge
    assert clock.cycle_over(tick, 150_000)        # within the driver's write guard of its end
    tick = clock.wait()                           # edge 40 ms: the estimate is back on it
    assert (tick.index, tick.late, tick.deadline_ns) == (4, False, 40_000_000)


def test_sim_backend_emulates_hardware_timing():
    daq = make_daq('sim', DaqConfig(sample_rate=1000.0))
    assert daq.clock.timing == 'hardware'
    assert make_daq('sim', DaqConfig(timing='software')).clock.timing == 'software'
    with daq:
        ticks = [daq.wait_for_next_sample() for _ in range(3)]
        assert daq.time_s == pytest.approx(0.001 * ticks[-1].index)   # plant time k T
    assert [tick.index for tick in ticks] == [0, 1, 2] or any(tick.late for tick in ticks)


def test_period_statistics_of_consecutive_ticks():
    t = FakeTime()
    clock = SampleClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    stats = PeriodStatistics(clock.period_ns)
    for extra_ns in (0, 0, 300_000, 0, 0):   # one wake-up 0.3 ms late
        tick = clock.wait()
        stats.record(type(tick)(tick.index, tick.deadline_ns, tick.woke_ns + extra_ns, False, 0))
    p = stats.percentiles_ms()
    assert stats.samples == 4 and p['max'] == pytest.approx(0.3)   # +0.3 then -0.3 ms
    assert p['p50'] == pytest.approx(0.15)


# --- sim backend ------------------------------------------------------------------------

def test_sim_backend_starts_hanging_and_logs_zero_volts(tmp_path):
    log = tmp_path / 'volts'
    daq = make_daq('sim', DaqConfig(sample_rate=1000.0), voltage_log=str(log))
    with daq:
        assert daq.read_counts() == (0, 0)
        assert float(log.read_text()) == 0.0
        daq.write_voltage(-1.25)
        assert float(log.read_text()) == -1.25
    assert daq.last_voltage == 0.0 and float(log.read_text()) == 0.0
    assert len(log.read_bytes()) == 32


def fake_clocked_sim(rate=100.0, **options):
    t = FakeTime()
    daq = SimulatedDaq(DaqConfig(sample_rate=rate), SimOptions(**options))
    daq.clock = SampleClock(1.0 / rate, now_ns=t.now, sleep_s=t.sleep)
    return t, daq


def test_sim_backend_turns_voltage_into_motor_torque():
    # From rest the arm starts as q1 = a1 t^2 / 2 with a1 = q1''(hanging, stall torque of V).
    volts = 2.0
    t, daq = fake_clocked_sim(rate=1000.0)
    with daq:
        daq.wait_for_next_sample()
        daq.write_voltage(volts)
        for _ in range(20):
            daq.wait_for_next_sample()
        arm_counts, pendulum_counts = daq.read_counts()
    a1, a2 = accelerations(PlantParams(), (0.0, math.pi, 0.0, 0.0), volts * STALL_GAIN)
    assert daq.time_s == pytest.approx(0.020)
    assert daq.state[0] == pytest.approx(0.5 * a1 * 0.020 ** 2, rel=0.01)
    assert daq.state[1] - math.pi == pytest.approx(0.5 * a2 * 0.020 ** 2, rel=0.01)
    assert arm_counts == angle_to_counts(daq.state[0], 4000)
    assert pendulum_counts == angle_to_counts(daq.state[1] - math.pi, 4000)


def test_the_sim_backend_s_rig_loses_torque_to_its_dead_zone_and_friction():
    from rip_model.effects import PlantEffects
    effects = PlantEffects(coulomb_arm=0.02, stiction_ratio=1.5, deadzone=0.03)
    held = 0.03 + 0.03 - 0.005   # stall torque below dead-zone + static friction (0.03 N m)
    for torque, moves in ((held, False), (0.12, True)):
        t, daq = fake_clocked_sim(rate=1000.0, effects=effects, pendulum_zero_offset=0.02)
        with daq:
            daq.wait_for_next_sample()
            daq.write_voltage(torque / STALL_GAIN)
            for _ in range(200):
                daq.wait_for_next_sample()
            arm_counts, pendulum_counts = daq.read_counts()
        # the smooth friction creeps (rip_model.effects): held means within a few mrad
        assert (abs(daq.state[0]) > 0.01) is moves, (torque, daq.state)
        # the pendulum counter reads the offset on top of the pendulum's motion
        assert pendulum_counts == angle_to_counts(daq.state[1] - math.pi + 0.02, 4000)


def test_each_joint_counts_with_its_own_encoder():
    """A 240-pulse arm encoder beside a 1000-pulse pendulum one (rigs mix encoders)."""
    t = FakeTime()
    config = DaqConfig(sample_rate=1000.0, arm_pulses_per_rev=240, pendulum_pulses_per_rev=1000)
    daq = SimulatedDaq(config, SimOptions())
    daq.clock = SampleClock(1.0 / 1000.0, now_ns=t.now, sleep_s=t.sleep)
    arm, pendulum = EncoderChannel(240), EncoderChannel(1000, math.pi)
    with daq:
        daq.wait_for_next_sample()
        daq.write_voltage(2.0)
        for _ in range(50):
            daq.wait_for_next_sample()
        arm_counts, pendulum_counts = daq.read_counts()
    assert arm_counts == angle_to_counts(daq.state[0], 960) != angle_to_counts(daq.state[0], 4000)
    assert pendulum_counts == angle_to_counts(daq.state[1] - math.pi, 4000)
    # each channel turns its own counts back into the angle, within one of its counts
    assert abs(arm.angle(arm_counts) - daq.state[0]) <= 2.0 * math.pi / 960
    assert abs(pendulum.angle(pendulum_counts) - daq.state[1]) <= 2.0 * math.pi / 4000


def test_sim_voltage_acts_from_the_moment_it_is_written():
    t, daq = fake_clocked_sim()
    with daq:
        daq.wait_for_next_sample()      # t = 0
        t.ns += 4_000_000               # 4 ms later, between two samples
        daq.write_voltage(2.0)
        daq.wait_for_next_sample()      # t = 10 ms: 6 ms of torque from rest
        q1 = daq.state[0]
    a1, _ = accelerations(PlantParams(), (0.0, math.pi, 0.0, 0.0), 2.0 * STALL_GAIN)
    assert q1 == pytest.approx(0.5 * a1 * 0.006 ** 2, rel=0.01)


def test_sim_backend_advances_all_the_time_of_a_late_cycle():
    t, daq = fake_clocked_sim(initial_state=(0.0, math.pi - 0.2, 0.0, 0.0))
    with daq:
        daq.wait_for_next_sample()
        t.ns += 45_000_000
        tick = daq.wait_for_next_sample()
        assert (tick.index, tick.late, tick.missed) == (4, True, 3)
        assert daq.time_s == pytest.approx(0.040)


def test_sim_backend_on_the_card_s_clock_samples_on_the_card_s_edges():
    t = FakeTime()
    daq = SimulatedDaq(DaqConfig(sample_rate=100.0), SimOptions())
    daq._card = EmulatedCardClock(0.010, now_ns=t.now, sleep_s=t.sleep)
    latency = iter([50_000, 50_000, 20_000])

    def wait_with_latency():
        late = daq._card()
        t.ns += next(latency)
        return late
    daq.clock = HardwareSampleClock(0.010, wait_with_latency, now_ns=t.now, warmup_edges=0)
    with daq:
        daq.wait_for_next_sample()
        assert daq.wait_for_next_sample().index == 1 and daq.time_s == pytest.approx(0.010)
        t.ns += 25_000_000             # overran past edges 20 and 30 ms
        tick = daq.wait_for_next_sample()
        # woke 20 us after edge 40 ms, sooner than the estimate (50 us) lags the edges: the
        # host counts one edge short; the plant is sampled on the card's edge all the same
        assert (tick.index, tick.late) == (3, True)
        assert daq.time_s == pytest.approx(0.040)


def test_driver_loop_applies_commands_at_once_and_reports_the_held_torque():
    t, daq = fake_clocked_sim()
    safety = layer()
    loop = DriverLoop(daq, EncoderChannel(), EncoderChannel(initial_angle=math.pi),
                      VelocityEstimator(0.01), safety, stamp_ns=t.now,
                      monotonic_s=lambda: t.ns * 1e-9)
    with daq:
        first = loop.cycle()                       # t = 0: nothing commanded yet
        assert first.state == (0.0, math.pi, 0.0, 0.0)
        assert (first.applied_torque, first.output.volts) == (0.0, 0.0)
        assert first.output.fault.startswith('watchdog')
        t.ns += 1_000_000                          # the controller answers 1 ms later
        assert loop.command(0.1) == ''
        assert daq.last_voltage == pytest.approx(0.1 / STALL_GAIN)   # written at once
        second = loop.cycle()                      # t = 10 ms
        assert second.applied_torque == 0.1 and second.output.torque == 0.1
        # 0 V for the 1 ms until the command, then its voltage for 9 ms
        assert second.mean_volts == pytest.approx(0.9 * 0.1 / STALL_GAIN)
        assert daq.state[0] > 0.0                  # it moved during the first period
        t.ns += 25_000_000                         # silence: stale at the next sample
        third = loop.cycle()
        assert third.applied_torque == 0.1 and third.output.torque == 0.0
        assert third.mean_volts == second.output.volts   # the cycle's write, held since
        assert daq.last_voltage == 0.0
        assert loop.cycle().applied_torque == 0.0


def test_nothing_is_written_after_close(tmp_path):
    t, daq = fake_clocked_sim(voltage_log=str(tmp_path / 'volts'))
    loop = DriverLoop(daq, EncoderChannel(), EncoderChannel(initial_angle=math.pi),
                      VelocityEstimator(0.01), layer(), monotonic_s=lambda: t.ns * 1e-9)
    daq.open()
    loop.cycle()
    loop.command(0.5)
    assert daq.last_voltage > 0.0
    loop.close()
    loop.command(0.5)                     # a command that arrives during shutdown
    assert daq.last_voltage == 0.0 and float((tmp_path / 'volts').read_text()) == 0.0
    with pytest.raises(DaqIOError, match='closed'):
        daq.write_voltage(1.0)


def test_sim_fault_injection_and_output_range(tmp_path):
    log = tmp_path / 'volts'
    with pytest.raises(SimulatedDaqFault):
        with make_daq('sim', DaqConfig(), voltage_log=str(log)) as daq:
            daq.write_voltage(0.7)
            with pytest.raises(DaqIOError, match='outside the output range'):
                daq.write_voltage(10.5)
            daq.raise_in_next_cycle()
            daq.read_counts()
    assert float(log.read_text()) == 0.0


def test_unknown_backend():
    with pytest.raises(DriverParameterError, match='unknown backend'):
        make_daq('labjack', DaqConfig())
