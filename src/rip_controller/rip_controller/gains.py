# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Controller parameters: the paper's gains, the adaptive networks, swing-up and supervision.

Names are the ROS parameter names of the controller node; each field's `param` carries its
meaning, unit and range (rip_core.params).

Sign conventions of the adaptive networks (README, slip 5): the update laws are written as
    W_f' = K_f y phi_f - |K_f| k_wf |y| (W_f - W_f0)           (41) + leakage
    W_g' = K_g y u phi_g - |K_g| k_wg |y| (W_g - W_g0)          (42) + leakage
with y' = ... - F - G u (eq. 19). The Lyapunov function (32) then decreases only for
K_f < 0 and K_g < 0, which are the paper's values (K_f = -10, K_g = -2.5 in simulation,
-0.85 / -0.65 on the rig); the text's "W' = -K y phi" with negative K is a sign slip.

k_wf, k_wg (the paper's undefined k_w, README, slip 8) are read as e-modification gains:
a leakage toward the initial weights W0, proportional to |y|, which keeps the weights
bounded when the estimation error cannot reach zero (noise, quantization) and vanishes
when tracking is perfect.

The singular robust term u_s of eq. (43) is replaced by the bounded u_s = eta tanh(y / w):
it enters u with the sign of k3 y, adding -eta y tanh(y/w) <= 0 to V' - extra damping of
at most eta [rad/s^2].
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from rip_controller.errors import GainError
from rip_controller.tracking import check_gain_condition
from rip_core.params import param
from rip_model.params import PlantParams

BALANCE_LAWS = ('adaptive', 'exact', 'lqr')
WEIGHT_INITS = ('online', 'nominal', 'zero')


# Sampled-loop bounds (check_sampled_gains): forward Euler of y' = -k3 y and of the
# e-modification are only faithful for steps well inside their stability limits.
MAX_K3_PERIOD = 1.0         # k3 T: the sampled y-decay y[k+1] = (1 - k3 T) y[k] stays monotone
LEAKAGE_Y = 10.0            # rad/s, the |y| at which the leakage factor is checked
MIN_LEAKAGE_FACTOR = 0.5    # 1 - T |K| k_w |y| at that |y| must stay above this
MIN_OFFSET_PERIODS = 20     # the zero offset's time constant spans at least this many periods


def check_sampled_gains(p: 'ControllerParams') -> None:
    """Refuse gains that the sampled loop cannot realise at T = 1 / control_rate."""
    t = 1.0 / p.control_rate
    if 0.0 < p.pendulum_offset_time < MIN_OFFSET_PERIODS * t:
        raise GainError(f'pendulum_offset_time {p.pendulum_offset_time:g} s is under '
                        f'{MIN_OFFSET_PERIODS} periods at {p.control_rate:g} Hz: the estimate '
                        'low-passes the balance loop\'s own motion, use at least '
                        f'{MIN_OFFSET_PERIODS * t:g} s (or 0: no estimate)')
    if p.k3 * t > MAX_K3_PERIOD:
        raise GainError(f'k3 T = {p.k3 * t:.3g} exceeds {MAX_K3_PERIOD} at control_rate '
                        f'{p.control_rate:g} Hz: the sampled decay of y overshoots; use k3 <= '
                        f'{MAX_K3_PERIOD * p.control_rate:g} 1/s or a faster loop')
    for gain, leak, name in ((p.K_f, p.k_wf, 'f'), (p.K_g, p.k_wg, 'g')):
        factor = 1.0 - t * abs(gain) * leak * LEAKAGE_Y
        if factor < MIN_LEAKAGE_FACTOR:
            raise GainError(f'leakage factor 1 - T |K_{name}| k_w{name} |y| = {factor:.3g} at '
                            f'|y| = {LEAKAGE_Y:g} rad/s is below {MIN_LEAKAGE_FACTOR} at '
                            f'{p.control_rate:g} Hz: lower K_{name} or k_w{name}')


@dataclass(frozen=True)
class ControllerParams:
    # filtered error and closed-loop gains, eqs. (17), (20), (31)
    k1: float = param(1.0, 'weight of e1 in y, eq. (17); condition (18): 0 < k1 < P5/P7',
                      '1/s', 0.0, 1000.0)
    k2: float = param(5.0, 'weight of e2 in y, eq. (17); condition (18) bounds it below',
                      '1/s', 0.0, 1000.0)
    k3: float = param(18.0, 'decay rate of y, eqs. (20), (31)', '1/s', 0.0, 1000.0)
    # adaptive networks, eqs. (24)-(27), (41), (42)
    K_f: float = param(-10.0, 'learning gain of the F network, eq. (41); < 0', '1',
                       -1000.0, 0.0)
    K_g: float = param(-2.5, 'learning gain of the G network, eq. (42); < 0', '1', -1000.0, 0.0)
    k_wf: float = param(0.1, 'e-modification (leakage) gain of the F network', '1', 0.0, 100.0)
    k_wg: float = param(0.35, 'e-modification (leakage) gain of the G network', '1', 0.0,
                        100.0)
    G_min: float = param(1.0, 'G_hat is kept <= -G_min, Remark 2', 'rad/(s^2 N m)', 0.0,
                         1000.0)
    eta: float = param(1.0, 'bound of the robust term eta tanh(y / robust_width)', 'rad/s^2',
                       0.0, 1000.0)
    robust_width: float = param(0.5, 'y scale of the robust term', 'rad/s', 0.0, 1000.0)
    hidden_neurons: int = param(10, 'hidden neurons per network', '1', 1, 1000, read_only=True)
    nn_seed: int = param(1, 'seed of the fixed input weights V in [-1, 1]', '1', 0, 2**31 - 1,
                         read_only=True)
    weight_init: str = param('online', f'initial output weights: {", ".join(WEIGHT_INITS)} '
                             '(W0 fitted at each catch to the nominal model or the online '
                             "model's estimate, whichever has the larger |G|; to the nominal "
                             'model; or 0)', read_only=True)
    law: str = param('adaptive', f'balance law: {", ".join(BALANCE_LAWS)} (eq. 31 / eq. 20 / '
                     'discrete LQR)', read_only=True)
    u_max: float = param(1.0, 'torque saturation of the balance law', 'N m', 0.0, 100.0)
    # the sampled loop the controller runs in
    control_rate: float = param(1000.0, 'sample rate of the loop: LQR design, dt bound, gain '
                                'checks; set it to the plant or driver sample_rate (a '
                                'mismatch is logged)', 'Hz', 1.0, 100000.0)
    delay_samples: int = param(0, 'periods from sampling to the command acting, compensated by '
                               'the state predictor', '1', 0, 10)
    # discrete LQR (rip_controller.lqr): the catch stage and law 'lqr'
    lqr_catch: bool = param(True, 'catch with the LQR, then hand over to the balance law')
    lqr_q_arm: float = param(2.0, 'LQR Q weight of q1 - q_d', '1/rad^2', 0.0, 1e6)
    lqr_q_pendulum: float = param(40.0, 'LQR Q weight of q2', '1/rad^2', 0.0, 1e6)
    lqr_q_arm_velocity: float = param(0.2, "LQR Q weight of q1' - q_d'", 's^2/rad^2', 0.0, 1e6)
    lqr_q_pendulum_velocity: float = param(1.0, "LQR Q weight of q2'", 's^2/rad^2', 0.0, 1e6)
    lqr_r: float = param(20.0, 'LQR R weight of u', '1/(N m)^2', 0.0, 1e6)
    lqr_arm_error_max: float = param(1.0, '|q1 - q_d| seen by the LQR is clipped to this; it '
                                     'holds a pendulum zero offset delta only where K_q2 / K_q1 '
                                     '|delta| is less', 'rad', 0.0, 100.0)
    catch_horizon: float = param(1.0, 'rollout length of the catch test', 's', 0.0, 5.0)
    catch_level: float = param(0.3, 'LQR cost (lqr.value) the catch rollout must end below',
                               's', 0.0, 1e6)
    catch_torque_fraction: float = param(0.7, 'share of u_max the catch rollout may use, a '
                                         'margin for model error', '1', 0.0, 1.0)
    catch_arm_reach: float = param(0.7, 'share of arm_limit within which the catch '
                                   'rollout\'s arm must be able to stop under the brake', '1',
                                   0.0, 1.0)
    handover_level: float = param(0.1, 'LQR cost below which the LQR hands over to the law',
                                  's', 0.0, 1e6)
    handover_time: float = param(1.0, 'LQR -> balance law blend duration', 's', 0.0, 60.0)
    handback_level: float = param(1.0, 'LQR cost above which the LQR takes back over from the '
                                  'law; 0 = never', 's', 0.0, 1e6)
    max_handbacks: int = param(1, 'times the LQR hands over again once settled after a '
                               'hand-back; at the next hand-back it keeps the pendulum (until '
                               'handback_memory has passed, with 0 until the next catch)',
                               '1', 0, 1000)
    handback_memory: float = param(10.0, 'time after which a hand-back no longer counts towards '
                                   'max_handbacks (the LQR then hands over again once '
                                   'settled); 0 = until the next catch', 's', 0.0, 1e6)
    # swing-up (energy pumping with arm centring) and mode supervision
    swing_gain: float = param(50.0, 'swing-up pumping gain: torque per unit of e b',
                              'N m s/rad', 0.0, 10000.0)
    swing_energy_margin: float = param(0.05, 'swing-up target energy above upright', 'J', 0.0,
                                       10.0)
    swing_arm_kp: float = param(8.0, 'swing-up arm centring stiffness', 'N m/rad', 0.0, 1000.0)
    swing_arm_kd: float = param(3.0, 'swing-up arm centring damping', 'N m s/rad', 0.0, 1000.0)
    swing_u_max: float = param(1.0, 'torque limit during swing-up and the SAFE brake', 'N m',
                               0.0, 100.0)
    swing_apex_gain: float = param(0.5, 'energy-scale correction per observed apex; 0 = off',
                                   '1', 0.0, 1.0)
    catch_angle: float = param(0.35, '|q2| below which balance takes over', 'rad', 0.0, math.pi)
    catch_velocity: float = param(6.0, '|dq2| below which balance takes over', 'rad/s', 0.0,
                                  1000.0)
    fall_angle: float = param(0.7, '|q2| above which balance has failed', 'rad', 0.0, math.pi)
    max_falls: int = param(5, 'falls before SAFE; 0 = retry for ever', '1', 0, 1000)
    arm_limit: float = param(2.5, "|q1| above which the supervisor brakes the arm and goes "
                             "SAFE; keep it inside the driver's arm_soft_limit", 'rad', 0.0,
                             1000.0)
    brake_gain: float = param(1.0, "arm brake in SAFE, u = -brake_gain q1'", 'N m s/rad', 0.0,
                              1000.0)
    # online plant model of the swing-up and the catch test (rip_controller.online_model)
    online_model: bool = param(True, 'learn the plant model of the swing-up and the catch test '
                               'from the run; false: the nominal model')
    online_model_prior: float = param(0.3, "relative std of the nominal P as the online "
                                      "estimate's prior", '1', 0.0, 10.0)
    # feed-forward of the rig's torque losses (rip_controller.compensation)
    arm_friction_compensation: float = param(0.0, "the arm's Coulomb friction torque the "
                                             "command makes up for (rip ident fit)", 'N m',
                                             0.0, 10.0)
    arm_friction_learning: bool = param(True, "learn the arm's Coulomb friction in the online "
                                        'model and, where arm_friction_compensation is 0, '
                                        'make up for it in balance (with online_model)')
    deadzone_compensation: float = param(0.0, "the motor dead-zone the command makes up for",
                                         'N m', 0.0, 10.0)
    friction_velocity: float = param(0.05, 'arm speed over which the friction compensation '
                                     'turns from the direction pushed to the direction moved',
                                     'rad/s', 0.0, 100.0)
    # the pendulum encoder's zero (rip_controller.zero_offset)
    pendulum_offset: float = param(0.0, 'what the pendulum encoder reads with the pendulum '
                                   'truly upright (rip ident fit); the online estimate '
                                   'starts here', 'rad', -0.5, 0.5)
    pendulum_offset_time: float = param(1.0, 'time constant of the online estimate of the '
                                        'pendulum zero offset while balanced, at least 20 '
                                        'control periods; 0 = the estimate stays where it is',
                                        's', 0.0, 1000.0)
    pendulum_offset_limit: float = param(0.1, 'the offset estimate stays within +-this', 'rad',
                                         0.0, 0.5)
    # nominal model used by the exact law, the weight initialisation and condition (18)
    model: PlantParams = param(PlantParams(), 'nominal model (W0, exact law, LQR, predictor, '
                               'condition 18, prior of the online model)', read_only=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise GainError(f'{f.name} must be finite, got {value!r}')
        positive = ('k1', 'k2', 'k3', 'G_min', 'robust_width', 'u_max', 'swing_u_max',
                    'catch_angle', 'catch_velocity', 'fall_angle', 'arm_limit', 'control_rate',
                    'lqr_r', 'lqr_arm_error_max', 'catch_horizon', 'catch_level',
                    'handover_level', 'online_model_prior', 'friction_velocity')
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise GainError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('K_f', 'K_g'):
            if not getattr(self, name) < 0.0:
                raise GainError(
                    f'{name} must be < 0: the update W\' = {name} y phi decreases the Lyapunov '
                    f'function (32) only for a negative gain (got {getattr(self, name)!r})')
        for name in ('k_wf', 'k_wg', 'eta', 'swing_gain', 'swing_energy_margin',
                     'swing_arm_kp', 'swing_arm_kd', 'lqr_q_arm', 'lqr_q_pendulum',
                     'lqr_q_arm_velocity', 'lqr_q_pendulum_velocity', 'handover_time',
                     'handback_memory',
                     'brake_gain', 'pendulum_offset_time',
                     'arm_friction_compensation', 'deadzone_compensation',
                     'pendulum_offset_limit'):
            if getattr(self, name) < 0.0:
                raise GainError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if abs(self.pendulum_offset) > self.pendulum_offset_limit:
            raise GainError(f'|pendulum_offset| {abs(self.pendulum_offset)!r} rad '
                            f'exceeds pendulum_offset_limit {self.pendulum_offset_limit!r} rad')
        for name in ('catch_torque_fraction', 'catch_arm_reach'):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise GainError(f'{name} must be in (0, 1], got {getattr(self, name)!r}')
        if not 0.0 <= self.swing_apex_gain <= 1.0:
            raise GainError(f'swing_apex_gain must be in [0, 1], got {self.swing_apex_gain!r}')
        for name, high in (('delay_samples', 10), ('max_falls', 1000), ('max_handbacks', 1000)):
            if not 0 <= getattr(self, name) <= high:
                raise GainError(f'{name} must be in [0, {high}], got {getattr(self, name)}')
        if self.catch_horizon > 5.0:
            raise GainError(f'catch_horizon must be <= 5 s, got {self.catch_horizon!r}')
        check_sampled_gains(self)
        if not 1 <= self.hidden_neurons <= 1000:
            raise GainError(f'hidden_neurons must be in [1, 1000], got {self.hidden_neurons}')
        if self.weight_init not in WEIGHT_INITS:
            raise GainError(f'weight_init must be one of {WEIGHT_INITS}, got {self.weight_init!r}')
        if self.law not in BALANCE_LAWS:
            raise GainError(f'law must be one of {BALANCE_LAWS}, got {self.law!r}')
        limit = math.acos(self.model.P4 / self.model.P3) if self.model.P3 > self.model.P4 else 0.0
        if not self.catch_angle < self.fall_angle <= limit:
            raise GainError(
                f'need catch_angle < fall_angle <= arccos(P4/P3) = {limit:.3f} rad, the region '
                f'where G < 0 (eq. 19a); got catch_angle={self.catch_angle}, '
                f'fall_angle={self.fall_angle}')
        check = check_gain_condition(self.model, self.k1, self.k2)
        if not check.satisfied:
            raise GainError('gains violate condition (18): ' + '; '.join(check.failures))

    @property
    def period(self) -> float:
        """Control period T = 1 / control_rate [s]."""
        return 1.0 / self.control_rate

    def with_values(self, **changes) -> 'ControllerParams':
        """Return a validated copy; `model.P1`-style keys change the nominal model."""
        model_changes = {k.split('.', 1)[1]: float(v) for k, v in changes.items()
                         if k.startswith('model.')}
        plain = {k: v for k, v in changes.items() if not k.startswith('model.')}
        unknown = set(plain) - {f.name for f in fields(self)} | ({'model'} & set(plain))
        if unknown:
            raise GainError(f'unknown controller parameter(s): {", ".join(sorted(unknown))}')
        for name, value in plain.items():
            expected = type(getattr(self, name))
            if expected is float and isinstance(value, int) and not isinstance(value, bool):
                plain[name] = float(value)
            elif (not isinstance(plain[name], expected)
                  or isinstance(plain[name], bool) != (expected is bool)):
                raise GainError(f'{name} must be of type {expected.__name__}, '
                                f'got {type(value).__name__} {value!r}')
        model = self.model.with_values(**model_changes) if model_changes else self.model
        return replace(self, model=model, **plain)

    def flat(self) -> dict[str, object]:
        """All parameters with the nominal model flattened as model.P1 ... model.P7."""
        out = {k: v for k, v in asdict(self).items() if k != 'model'}
        out.update({f'model.{k}': v for k, v in self.model.as_dict().items()})
        return out
