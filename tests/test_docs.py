# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The docs tree builds with warnings as errors, and its reference names everything.

scripts/docs's build (Sphinx + MyST, -W) into a temporary directory: a broken internal link,
a page outside every toctree or a bad directive fails it. The built reference must name
every `rip` verb (the CLI page, from the parser itself), every node and parameter of the
parameter tables (generated from the nodes' own tables), and every topic and service name
of rip_msgs.names.
"""

import html
import re
import subprocess
import sys
from pathlib import Path

import pytest

from rip_bringup import cli
from rip_bringup.registry import NODES
from rip_msgs import names

ROOT = Path(__file__).resolve().parent.parent
TOPICS = tuple(i.name for i in names.TOPICS)
SERVICES = tuple(i.name for i in names.SERVICES)


@pytest.fixture(scope='module')
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp('html')
    run = subprocess.run([sys.executable, '-m', 'sphinx', '-W', '--keep-going', '-q', '-b',
                          'html', str(ROOT / 'docs'), str(out)], capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-4000:]
    return out


def text_of(page: Path) -> str:
    """The page's words, tags out and white space made single spaces."""
    words = html.unescape(re.sub(r'<[^>]+>', ' ', page.read_text(encoding='utf-8')))
    return ' '.join(words.split())


def test_every_verb_node_parameter_topic_and_service_is_in_the_reference(built):
    verbs = next(a for a in cli.build_parser()._actions if a.choices).choices
    cli_page = text_of(built / 'reference' / 'cli.html')
    assert [v for v in verbs if f'rip {v}' not in cli_page] == []
    parameters = text_of(built / 'reference' / 'parameters.html')
    for entry in NODES.values():
        if not entry.parameters:
            continue
        assert f'Node {entry.name} ' in parameters
        missing = [p for p in entry.specs() if p not in parameters]
        assert missing == [], (entry.name, missing)
    topics = text_of(built / 'reference' / 'topics.html')
    assert [t for t in (*TOPICS, *SERVICES) if t.lstrip('/') not in topics] == []


def test_the_readme_is_a_front_door():
    readme = (ROOT / 'README.md').read_text(encoding='utf-8')
    assert len(readme.splitlines()) <= 250
    for target in re.findall(r'\]\(((?!https?:)[^)#]+)\)', readme):
        assert (ROOT / target).exists(), f'README links to {target}, which is not there'
