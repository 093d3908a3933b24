# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The exit codes of the `rip` command, and which verbs end with NOT_MET and when.

One table for the code and the reference (docs/reference/bad-inputs.md is written from it by
rip_bringup.reference_pages): a verb that reports a failed check returns `not_met(VERB)`,
which only knows the verbs of NOT_MET_WHEN (tests/test_reference_pages.py finds every call).
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    """What `rip` returns to the shell."""

    OK = 0            # the command did what it was asked, every check passed
    NOT_MET = 1       # it ran to the end, and a check it reports did not pass (NOT_MET_WHEN)
    ERROR = 2         # bad input, a refused parameter, a node that failed: one line on stderr
    INTERRUPTED = 130  # Ctrl-C (SIGINT) in a command that does not stop on it by itself


MEANING = {
    ExitCode.OK: 'done; every check the command reports passed',
    ExitCode.NOT_MET: 'the command ran to the end and a check it reports did not pass '
                      '(the verbs below)',
    ExitCode.ERROR: 'an error, one line `rip VERB: error: ...` on stderr and no traceback: '
                    'bad input or a refused parameter (then nothing is started or written), a '
                    'missing file or driver, a node of a launched set that exited on its own '
                    'or had to be killed',
    ExitCode.INTERRUPTED: 'interrupted by Ctrl-C where the command has no orderly stop of its '
                          'own (`rip launch` stops its set on Ctrl-C and exits 0)',
}

# verb -> when it ends with NOT_MET
NOT_MET_WHEN = {
    'scenario run': 'a floor of the scenario was not met (`rip scenario list` shows them)',
    'scenario sweep': '`--require-balanced F` was given and a condition balanced in less '
                      'than the fraction F of its runs',
    'bag rerun': 'the recorded commands, the count of compared samples or the mode '
                 'transitions were not reproduced',
    'rig check': 'a check failed: the motor pulse moved the arm or the pendulum the wrong way '
                 '(the motor polarity or an encoder sign is to fix), or a first-contact check '
                 '(output-zero, timing, revolution, skipped-edges) failed',
}


def not_met(verb: str) -> ExitCode:
    """Return NOT_MET for `verb`, one of NOT_MET_WHEN (KeyError otherwise)."""
    if verb not in NOT_MET_WHEN:
        raise KeyError(f'{verb!r} is not in NOT_MET_WHEN; say there when it fails a check')
    return ExitCode.NOT_MET
