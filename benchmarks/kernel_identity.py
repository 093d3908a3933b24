# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The same numbers under every BLAS kernel: headless outputs compared bit for bit.

    python benchmarks/kernel_identity.py [--kernels K [K ...]] [--quick] [--ident-bag]
                                         [--other-cpu]

For each setting of OPENBLAS_CORETYPE (`inherited` is this shell's own, `unset` none, any
other name is OpenBLAS's, e.g. Prescott, Nehalem, Sandybridge, Haswell, Zen, SkylakeX; the
JSON says which kernel OpenBLAS really ran: this build runs Zen with Haswell's) one child
process runs, as a user types them, and each in its own subprocess:

- `rip scenario run NAME --json` for paper-case1, rig-100hz and swing-up;
- `rip scenario sweep --draws 2 --workers 1 --json` (the swing-up sweep, two plant draws);
- `rip ident compare --class paper-30 --draws 1 --workers 1 --json` (a simulated
  experiment, its fit and the closed loops with the nominal and the identified model);
- `rip launch sim --lockstep --compose --duration 5 --record BAG`, then
  `rip bag analyze BAG --json` (with --ident-bag also `rip launch sim --experiment ident
  --lockstep --record` and `rip ident fit BAG --json`).

Wall-clock fields (wall_time_s, sim_s_per_wall_s, the sweep's engine) and the bag's file
facts are dropped; everything else must be equal to the last bit across the settings.
--quick runs the headless ones alone: the scenarios and ident compare (what the suite runs).
--other-cpu adds two settings that stand for another CPU on this one: numpy without its
AVX-512 code (NPY_DISABLE_CPU_FEATURES), numba compiling for a generic x86-64 (NUMBA_CPU_NAME,
a cache of its own) and OpenBLAS's Prescott kernel; and the same with the C library's libm
told the CPU has no FMA and no AVX2 (GLIBC_TUNABLES), which is reported but not required
to match (see docs: glibc's FMA builds of sin, cos, exp round some results differently).
Last line: JSON with a digest per output and setting, and `identical`.
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from rip_core import kernel_cache

RIP = [sys.executable, '-m', 'rip_bringup.cli']
SCENARIOS = ('paper-case1', 'rig-100hz', 'swing-up')
DEFAULT_KERNELS = ('unset', 'Prescott', 'Nehalem', 'Sandybridge', 'Haswell', 'Zen')
VOLATILE_KEYS = frozenset({'wall_time_s', 'sim_s_per_wall_s', 'engine', 'recording', 'bags'})
OTHER_CPU = {'NPY_DISABLE_CPU_FEATURES': 'X86_V4 AVX512_ICL AVX512_SPR',
             'NUMBA_CPU_NAME': 'generic', 'OPENBLAS_CORETYPE': 'Prescott'}
NO_FMA_LIBM = {**OTHER_CPU, 'GLIBC_TUNABLES': 'glibc.cpu.hwcaps=-FMA,-AVX2'}
EXEMPT = ('other-cpu-no-fma-libm',)     # reported, not required to match


def without_volatile(value):
    """The JSON value with every wall-clock field removed, at any depth."""
    if isinstance(value, dict):
        return {k: without_volatile(v) for k, v in value.items() if k not in VOLATILE_KEYS}
    if isinstance(value, list):
        return [without_volatile(v) for v in value]
    return value


def rip(*args: str) -> str:
    """Run `rip ARGS` to its end; its stdout, or RuntimeError with its output's tail."""
    done = subprocess.run([*RIP, *args], capture_output=True, text=True, timeout=900)
    if done.returncode != 0:
        raise RuntimeError(f'rip {" ".join(args)} exited {done.returncode}: '
                           f'{done.stdout[-1500:]}{done.stderr[-1500:]}')
    return done.stdout


def rip_json(*args: str) -> dict:
    """The JSON line `rip ARGS` ends its output with."""
    return json.loads(rip(*args).strip().splitlines()[-1])


def child_outputs(workdir: Path, quick: bool, ident_bag: bool) -> dict[str, object]:
    """Every output of the list above, wall-clock fields dropped, by name."""
    out: dict[str, object] = {}
    for name in SCENARIOS:
        out[f'scenario {name}'] = rip_json('scenario', 'run', name, '--json')
    out['ident compare'] = rip_json('ident', 'compare', '--class', 'paper-30', '--draws', '1',
                                    '--workers', '1', '--json')
    if not quick:
        bag = workdir / 'lockstep'
        rip('launch', 'sim', '--lockstep', '--compose', '--duration', '5', '--record',
                  str(bag))
        out['lockstep bag analyze'] = rip_json('bag', 'analyze', str(bag), '--json')
        out['sweep'] = rip_json('scenario', 'sweep', '--draws', '2', '--workers', '1',
                                '--json')
    if ident_bag:
        experiment = workdir / 'ident'
        rip('launch', 'sim', '--experiment', 'ident', '--lockstep', '--record',
                  str(experiment), '--set', 'plant.sample_rate=250.0')
        out['ident fit'] = rip_json('ident', 'fit', str(experiment), '--json')
    return {k: without_volatile(v) for k, v in out.items()}


def openblas_core() -> str:
    """The kernel set numpy's OpenBLAS runs in this process (its own name for it)."""
    import numpy
    libs = sorted(Path(numpy.__file__).parent.parent.glob('numpy.libs/lib*openblas*'))
    if not libs:
        return 'unknown (no bundled OpenBLAS)'
    lib = ctypes.CDLL(str(libs[0]))
    for symbol in ('scipy_openblas_get_corename64_', 'openblas_get_corename64_',
                   'openblas_get_corename'):
        if hasattr(lib, symbol):
            getter = getattr(lib, symbol)
            getter.restype = ctypes.c_char_p
            return getter().decode()
    return 'unknown'


def setting_env(name: str, index: int) -> dict[str, str]:
    """The environment of one setting's child: its kernel, and a ROS domain of its own (the
    children run at once, and each launches a graph)."""
    base = int(os.environ.get('ROS_DOMAIN_ID') or 40 + os.getpid() % 50)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str((base + 1 + index) % 100))
    if name == 'other-cpu':
        env.update(OTHER_CPU)
    elif name == 'other-cpu-no-fma-libm':
        env.update(NO_FMA_LIBM)
    elif name == 'unset':
        env.pop('OPENBLAS_CORETYPE', None)
    elif name != 'inherited':
        env['OPENBLAS_CORETYPE'] = name
    if 'NUMBA_CPU_NAME' in env and env.get('NUMBA_CPU_NAME') != os.environ.get('NUMBA_CPU_NAME'):
        # numba's cache keys on the CPU it compiled for; a directory of its own (per user and
        # version of the kernels' source, as rip_core.kernel_cache names the user's) keeps the
        # user's cache as it is
        generic = Path(tempfile.gettempdir()) / f'rip-numba-generic-{os.getuid()}'
        env['NUMBA_CACHE_DIR'] = str(generic / kernel_cache.source_digest())
    return env


def run_setting(name: str, index: int, quick: bool, ident_bag: bool) -> subprocess.Popen:
    args = [sys.executable, __file__, '--child'] + (['--quick'] if quick else []) + (
        ['--ident-bag'] if ident_bag else [])
    return subprocess.Popen(args, env=setting_env(name, index), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()[:16]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--kernels', nargs='+', default=list(DEFAULT_KERNELS))
    parser.add_argument('--quick', action='store_true')
    parser.add_argument('--ident-bag', action='store_true')
    parser.add_argument('--other-cpu', action='store_true')
    parser.add_argument('--parallel', type=int, default=2, help='settings run at once')
    parser.add_argument('--child', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        with tempfile.TemporaryDirectory(prefix='rip-kernel-') as tmp:
            outputs = child_outputs(Path(tmp), args.quick, args.ident_bag)
            print(json.dumps({'core': openblas_core(), 'outputs': outputs}))
        return 0
    settings = list(args.kernels) + (['other-cpu', *EXEMPT] if args.other_cpu else [])
    load_start = os.getloadavg()[0]
    results: dict[str, dict] = {}
    cores: dict[str, str] = {}
    for start in range(0, len(settings), max(1, args.parallel)):
        batch = settings[start:start + max(1, args.parallel)]
        running = {name: run_setting(name, start + i, args.quick, args.ident_bag)
                   for i, name in enumerate(batch)}
        for name, child in running.items():
            stdout, stderr = child.communicate(timeout=3600)
            if child.returncode != 0:
                print(f'{name}: the child failed ({child.returncode}): {stderr[-2000:]}',
                      file=sys.stderr)
                return 1
            child_json = json.loads(stdout.strip().splitlines()[-1])
            results[name], cores[name] = child_json['outputs'], child_json['core']
    reference = settings[0]
    table: dict[str, dict[str, str]] = {}
    differing: list[str] = []
    for output in results[reference]:
        table[output] = {name: digest(results[name][output]) for name in settings}
        required = {table[output][n] for n in settings if n not in EXEMPT}
        if len(required) != 1:
            differing.append(output)
    width = max(len(s) for s in settings)
    print('OpenBLAS kernels: ' + ', '.join(f'{n} -> {cores[n]}' for n in settings))
    for output, row in table.items():
        print(f'{output}:')
        for name in settings:
            same = '=' if row[name] == row[reference] else 'DIFFERS'
            print(f'  {name:<{width}}  {row[name]}  {same}')
    figures = {name: results[name].get('scenario rig-100hz', {}).get('rms_e1_rad')
               for name in settings}
    print(json.dumps({'benchmark': 'kernel_identity', 'settings': settings,
                      'identical': not differing, 'differing': differing,
                      'openblas_cores': cores,
                      'load_average': [round(load_start, 2), round(os.getloadavg()[0], 2)],
                      'digests': table, 'rig_100hz_rms_e1_rad': figures}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
