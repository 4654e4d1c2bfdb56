"""
The README's graph table says what the registry (dragon_ros.graph_names) says.

Each topic is in its publisher's "publishes" cell and in each reader's "subscribes" cell, each
service and action in its server's "serves" cell, every node of the graph has its row, and no
row names a topic or service the registry does not have.
"""

from pathlib import Path
import re

from dragon_bringup.processes import NODES
from dragon_ros.graph_names import ACTIONS, CLIENT, SERVICES, TOPICS

README = Path(__file__).resolve().parents[1] / 'README.md'


def _rows():
    text = README.read_text()
    table = text[text.index('## The graph at a glance'):]
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) == 5 and cells[0].startswith('`') and cells[0] != '`node`':
            rows[cells[0].strip('`')] = {'package': cells[1], 'publishes': cells[2],
                                         'subscribes': cells[3], 'serves': cells[4]}
        elif rows and not line.startswith('|'):
            break
    return rows


def _names(cell):
    return set(re.findall(r'`([a-z_/]+)`', cell))


def test_every_node_has_its_row_with_its_package_and_executable():
    rows = _rows()
    assert set(rows) == {n.name for n in NODES}
    for node in NODES:
        assert '`%s`, `%s`' % (node.package, node.executable) == rows[node.name]['package']


def test_topics_services_and_actions_are_where_the_registry_puts_them():
    rows = _rows()
    for topic in TOPICS:
        if topic.publisher != CLIENT:   # a topic your stack publishes has no row of its own
            assert topic.name in _names(rows[topic.publisher]['publishes']), topic
        for reader in topic.subscribers:
            assert topic.name in _names(rows[reader]['subscribes']), (topic, reader)
    for entry in SERVICES + ACTIONS:
        assert entry.name in _names(rows[entry.server]['serves']), entry
    known = ({t.name for t in TOPICS} | {s.name for s in SERVICES} | {a.name for a in ACTIONS}
             | {'viewer/contact_markers'})
    for name, row in rows.items():
        for cell in ('publishes', 'subscribes', 'serves'):
            assert _names(row[cell]) <= known, (name, cell, _names(row[cell]) - known)
