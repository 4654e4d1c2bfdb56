"""
Every recipe as printed (#24): each shell command and Python snippet of README.md and docs/*.md.

The blocks of one file run in order, in a scratch folder where the workspace's ``scripts``,
``install``, ``src``, ``Makefile`` and ``.venv`` are linked (so ``scripts/ros2_run ...`` works as
printed from the workspace root, and what the recipes write stays out of the checkout), with
this test run's ROS_DOMAIN_ID. ```` ```sh ````, ```` ```bash ```` and ```` ```python ```` blocks
run; ```` ```yaml ```` blocks must parse; other blocks (```` ```text ````: output shown) are
not run. An HTML comment on the line before a block says how to run it:

- ``<!-- not run: REASON -->`` — the block is not runnable here; the reason is printed;
- ``<!-- run: with the graph -->`` — ``dragon_bringup`` runs while the block runs;
- ``<!-- run: N times with the graph -->`` — the same, the block run N times, each must pass;
- ``<!-- run: saved as NAME -->`` — the block is a file the next blocks use, written as NAME;
- ``<!-- run: interrupted after N s -->`` — a command that runs until Ctrl-C: SIGINT after N
  s, and it must exit 0. Such a command is a server that binds the ports it prints (the
  viewer's 8765 and 8766), so it runs in a network namespace of its own (``unshare --net``,
  loopback up) where those ports are free whatever else this machine runs (another test's
  viewer, a ``make run``); where no namespace can be made it runs as is.

Recipes use real names (``answers``, ``my_dragon.yaml``, ``runs/my_bag``), no placeholders: a
README edit that breaks a recipe turns this red.
"""

from dataclasses import dataclass
import functools
import os
from pathlib import Path
import re
import signal
import subprocess
import time

from graph_helpers import Bringup, wait_for
from liveness import liveness_s
import pytest
import yaml

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / 'README.md'] + sorted((ROOT / 'docs').glob('*.md'))
LINKED = ('scripts', 'install', 'src', 'Makefile', '.venv', 'requirements.txt', 'colcon.meta')
FENCE = re.compile(r'^```([\w+-]*)\s*$')
MARKER = re.compile(r'^<!--\s*(not run|run):\s*(.*?)\s*-->\s*$')
RUNNABLE = ('sh', 'bash', 'python')


@dataclass(frozen=True)
class Block:
    """One fenced block: file, first line (1-based), language, text, the marker before it."""

    path: Path
    line: int
    lang: str
    text: str
    marker: tuple

    def where(self):
        """Return 'README.md:12' for messages."""
        return '%s:%d' % (self.path.relative_to(ROOT), self.line)


def blocks(path):
    """Return the fenced blocks of a markdown file, each with the marker comment above it."""
    lines = path.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        match = FENCE.match(lines[i])
        if not match:
            i += 1
            continue
        end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith('```'))
        above = lines[i - 1] if i > 0 else ''
        marker = MARKER.match(above)
        out.append(Block(path, i + 1, match.group(1), '\n'.join(lines[i + 1:end]) + '\n',
                         marker.groups() if marker else ('run', '')))
        i = end + 1
    return out


def _scratch(tmp_path):
    for name in LINKED:
        if (ROOT / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / 'runs').mkdir()
    return tmp_path


def _command(block, folder):
    if block.lang == 'python':
        script = folder / ('_recipe_%d.py' % block.line)
        script.write_text(block.text)
        return ['scripts/ros_env.sh', 'python', script.name]
    script = folder / ('_recipe_%d.sh' % block.line)
    script.write_text(block.text)
    return ['bash', '-e', '-o', 'pipefail', script.name]


@functools.lru_cache(maxsize=1)
def _own_network():
    """Return the prefix that runs a command in a fresh network namespace, or () if none can."""
    prefix = ('unshare', '--net', 'sh', '-c', 'ip link set lo up && exec "$@"', 'recipe')
    try:
        probe = subprocess.run(prefix + ('true',), capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return ()
    return prefix if probe.returncode == 0 else ()


def _run(block, folder, interrupt_after=None):
    """Run one block (a server in a network of its own); return (exit code, output)."""
    command = _command(block, folder)
    if interrupt_after is not None:
        command = list(_own_network()) + command
    proc = subprocess.Popen(command, cwd=folder, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        if interrupt_after is not None:
            time.sleep(interrupt_after)
            os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=liveness_s(3.0))
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return None, out
    return proc.returncode, out


def _with_graph(fn):
    graph = Bringup('--quiet')
    try:
        assert wait_for(lambda: 'graph up' in graph.output() or graph.popen.poll() is not None,
                        liveness_s(3.0)), graph.output()
        assert 'graph up' in graph.output(), graph.output()
        return fn()
    finally:
        graph.interrupt()
        graph.close()


def _run_block(block, folder):
    kind, detail = block.marker
    if kind == 'not run':
        assert detail, '%s: a block not run must say why' % block.where()
        return 'not run: ' + detail
    saved = re.fullmatch(r'saved as (\S+)', detail)
    if saved:
        (folder / saved.group(1)).write_text(block.text)
        if block.lang == 'yaml':
            yaml.safe_load(block.text)
        return 'saved as ' + saved.group(1)
    if block.lang == 'yaml':
        yaml.safe_load(block.text)
        return 'parsed'
    if block.lang not in RUNNABLE:
        return 'shown'
    interrupted = re.fullmatch(r'interrupted after (\d+) s', detail)
    times = re.fullmatch(r'(\d+) times with the graph', detail)
    if interrupted:
        code, out = _run(block, folder, interrupt_after=float(interrupted.group(1)))
        assert code == 0, '%s exited %s:\n%s' % (block.where(), code, out[-3000:])
        return 'ran, interrupted'
    if times or detail == 'with the graph':
        count = int(times.group(1)) if times else 1
        results = _with_graph(lambda: [_run(block, folder) for _ in range(count)])
        failed = [(code, out) for code, out in results if code != 0]
        assert not failed, '%s failed %d of %d times; first:\n%s' % (
            block.where(), len(failed), count, failed[0][1][-3000:])
        return 'ran %d times with the graph' % count
    assert detail == '', '%s: unknown marker %r' % (block.where(), detail)
    code, out = _run(block, folder)
    assert code == 0, '%s exited %s:\n%s' % (block.where(), code, out[-3000:])
    return 'ran'


def test_every_markdown_file_has_its_blocks_found():
    """The parser sees the README's recipes (a broken fence would hide them from the test)."""
    found = blocks(ROOT / 'README.md')
    assert sum(b.lang in RUNNABLE for b in found) >= 4, found


@pytest.mark.parametrize('path', DOCS, ids=[p.name for p in DOCS])
def test_every_recipe_runs_as_printed(tmp_path, path):
    folder = _scratch(tmp_path)
    for block in blocks(path):
        outcome = _run_block(block, folder)
        print('%s (%s): %s' % (block.where(), block.lang or 'text', outcome))


def test_the_readme_stays_a_readme():
    """At most 200 lines (issue 21): the figures and reasoning live in docs/, linked from it."""
    lines = (ROOT / 'README.md').read_text(encoding='utf-8').splitlines()
    assert len(lines) <= 200, len(lines)
    for linked in ('docs/your_path.md', 'docs/bags.md', 'docs/performance.md'):
        assert '](%s' % linked in '\n'.join(lines), linked
