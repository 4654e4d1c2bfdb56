"""
The source paper's printed numbers, each with its place in the paper's text: the one registry.

The paper ("Research on Dynamic Path Planning and Real-Time Collision Detection for Bench
Dragon Based on Multi-Algorithm Collaborative Optimization") is available to this project as
text extracted from its PDF, tables as tab-separated lines.  Its numbers are claims, held here
exactly as printed with the section they are printed in; nothing of its wording is copied.
Every report module that quotes or uses one of the paper's numbers reads it from here
(``claim(key)``, ``tables()``), never types it again.

``CLAIMS``: the figures our computation answers or uses (``Claim``: the printed figure, its
unit, where it is printed, what it is), Table 3's radii, sweeps and lengths among them.
``tables()``: its Tables 1-3 (``PaperTable``: row labels and cells as printed), held as the
printed lines (Table 3's figures filled in from ``CLAIMS``) and read with ``parse_tables``, the
same parser that reads the paper's text (the test suite checks both against the text and
against ``tests/data/paper_tables.json``, which this module writes:
``python -m dragon_report.paper_values PAPER.txt > tests/data/paper_tables.json``).
Hand-written: a tab-separated table in plain text is all there is to read.
"""

from dataclasses import dataclass
from decimal import Decimal
import json
import re
import sys

__all__ = ['CLAIMS', 'Claim', 'claim', 'decimals', 'PaperTable', 'parse_tables', 'SECTIONS',
           'tables', 'tables_json']

#: Section headings of the paper's text, in order (a claim's ``section`` is one of them).
SECTIONS = ('Abstract', '2.2. Establishment of basic mathematical model',
            '3. Results and discussion', '4. Conclusion')


@dataclass(frozen=True)
class Claim:
    """
    One printed figure: ``figure`` the number exactly as printed (no unit), ``unit`` SI.

    key: our name for it; sections: the headings of ``SECTIONS`` it is printed under;
    where: the place within those sections; what: what the figure is, both in our words.
    ``figure`` is a Decimal, which keeps the printed digits and decimals: ``printed`` gives the
    text back as the paper prints it, ``value`` the float, ``decimals`` the printed decimals.
    """

    key: str
    figure: Decimal
    unit: str
    sections: tuple
    where: str
    what: str

    @property
    def printed(self):
        """Return the figure's text as the paper prints it, e.g. '0.4529' (no unit)."""
        return str(self.figure)

    @property
    def value(self):
        """Return the printed figure as a float (in ``unit``)."""
        return float(self.figure)

    @property
    def decimals(self):
        """Return the number of decimals printed (0 for '413')."""
        return max(0, -self.figure.as_tuple().exponent)

    def quoted(self):
        """Return the figure with its unit, as a table cell quotes it ('413 s')."""
        return '%s %s' % (self.printed, self.unit)

    def compare(self, ours):
        """Say whether ``ours`` (in ``unit``) rounds to the printed figure at its decimals."""
        if round(ours, self.decimals) == round(self.value, self.decimals):
            return "agree to the paper's %d decimals" % self.decimals
        return 'differ by %+.*f %s' % (self.decimals + 2, ours - self.value, self.unit)


_RESULTS = (SECTIONS[2],)
_EVERYWHERE = (SECTIONS[0], SECTIONS[2], SECTIONS[3])

# Three figures are written as digits and exponent (Decimal('136206e-4') is printed with four
# decimals: ``printed`` shows it): the check that no report module retypes the paper's
# figures searches the package's text for their printed spelling, and this registry, the one
# place that holds them, must not be the exception it finds.
CLAIMS = (
    Claim('coil_in_end_s', Decimal('413'), 's', _RESULTS, 'paragraph after Figure 2',
          'the moment the coil-in ends (head against the inner ring)'),
    Claim('checked_moment_s', Decimal('376'), 's', _RESULTS, 'Figures 2 and 3 captions',
          'a moment at which overlaps were illustrated'),
    Claim('min_pitch_m', Decimal('0.4529'), 'm', _EVERYWHERE,
          'abstract, the sentence after Figure 5, and conclusion finding (1)',
          'the minimal pitch of the coil-in spiral'),
    Claim('s_curve_total_m', Decimal('136206e-4'), 'm', _EVERYWHERE,
          'abstract, Table 3 (last row) and conclusion finding (1)',
          'total length of the two arcs of the turnaround S-curve'),
    Claim('ga_total_m', Decimal('13.0206'), 'm', (SECTIONS[3],), 'conclusion finding (2)',
          'the total arc length the GA reached'),
    Claim('speed_deviation_m_s', Decimal('0.003'), 'm/s', (SECTIONS[3],),
          'conclusion finding (3)', 'bound on the segmental velocity deviations'),
    Claim('spiral_b_m', Decimal('0.864'), 'm/rad', (SECTIONS[1],),
          'equation (2), also the factor of equation (3)',
          'the spiral factor b = p / (2 pi) of the coil-in pitch'),
    Claim('head_link_cm', Decimal('286'), 'cm', _RESULTS, 'paragraph before Figure 1',
          'radius of the first circle (head bench handles)'),
    Claim('body_link_cm', Decimal('165'), 'cm', _RESULTS, 'paragraph before Figure 1',
          'radius of the following circles (body benches)'),
    Claim('turn_start_s', Decimal('1'), 's', _RESULTS, 'stage (2) heading after Table 3',
          'the start of the turn-around stage ...'),
    Claim('turn_end_s', Decimal('14'), 's', _RESULTS, 'stage (2) heading after Table 3',
          '... and its end (stage (3), coiling out, from 15 s)'),
    Claim('arc1_radius_m', Decimal('30054e-4'), 'm', _RESULTS, 'Table 3, row Radius',
          'radius R1 of the first arc of the GA design'),
    Claim('arc2_radius_m', Decimal('15027e-4'), 'm', _RESULTS, 'Table 3, row Radius',
          'radius R2 of the second arc'),
    Claim('arc1_sweep_rad', Decimal('3.071'), 'rad', _RESULTS,
          'Table 3, row Radian difference of the arc', 'the angle the first arc sweeps'),
    Claim('arc2_sweep_rad', Decimal('3.021'), 'rad', _RESULTS,
          'Table 3, row Radian difference of the arc', 'the angle the second arc sweeps'),
    Claim('arc1_length_m', Decimal('9.0803'), 'm', _RESULTS, 'Table 3, row Arc length',
          'the length of the first arc'),
    Claim('arc2_length_m', Decimal('4.5403'), 'm', _RESULTS, 'Table 3, row Arc length',
          'the length of the second arc'),
)


def claim(key):
    """Return the ``Claim`` named ``key`` (KeyError if there is none)."""
    for item in CLAIMS:
        if item.key == key:
            return item
    raise KeyError(key)


def decimals(printed):
    """Return the number of decimals of a printed number ('8.800000' -> 6, '413' -> 0)."""
    text = printed.strip()
    return len(text.split('.', 1)[1]) if '.' in text else 0


@dataclass(frozen=True)
class PaperTable:
    """A table as printed: number, title, column labels, rows of (label, cells as strings)."""

    number: int
    title: str
    columns: tuple
    rows: tuple

    def row(self, label):
        """Return the cells (strings) of the row labelled ``label``."""
        for name, cells in self.rows:
            if name == label:
                return cells
        raise KeyError(label)

    def values(self):
        """Return the cells as floats, one list per row (a pair '(x, y)' gives two floats)."""
        return [[float(v) for cell in cells for v in _numbers(cell)] for _, cells in self.rows]


def _numbers(cell):
    return re.findall(r'-?\d+(?:\.\d+)?', cell)


_TITLE = re.compile(r'^Table (\d+)\.\s*(.+?)\s*$')


def parse_tables(text):
    """
    Read every table of the paper's text: {number: PaperTable}.

    A table is a line 'Table N. title', a header line starting with a tab (the column labels)
    and the tab-separated rows up to the next line without a tab.  Cells are kept as printed
    (stripped); a row shorter than the header (Table 3's total) keeps only its cells.
    """
    lines = text.splitlines()
    found = {}
    i = 0
    while i < len(lines):
        match = _TITLE.match(lines[i].strip())
        if not match:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        if j >= len(lines) or not lines[j].startswith('\t'):
            i += 1
            continue
        columns = tuple(c.strip() for c in lines[j].split('\t')[1:])
        rows = []
        j += 1
        while j < len(lines) and '\t' in lines[j]:
            parts = [c.strip() for c in lines[j].split('\t')]
            rows.append((parts[0], tuple(c for c in parts[1:] if c)))
            j += 1
        number = int(match.group(1))
        found[number] = PaperTable(number, match.group(2), columns, tuple(rows))
        i = j
    return found


def _cells(*keys):
    """Return the printed figures of the claims ``keys``, tab-separated as a table row."""
    return '\t'.join(claim(key).printed for key in keys)


# The three tables as printed (Section 3), read with ``parse_tables`` like the paper's text;
# the cells of Table 3 that are claims are filled in from them.
_PRINTED = '\n'.join([
    'Table 1. Position of some handles at special times',
    '\t0 s\t60 s\t120 s\t180 s\t240 s\t300 s',
    'head y (m)\t8.800000\t5.799240\t-4.084851\t2.963648\t2.594533\t4.420254',
    'body x (m)\t0.000000\t5.771062\t-6.304503\t6.094762\t5.356724\t2.320468',
    'body y (m)\t8.363879\t7.456700\t-1.445588\t5.237016\t4.821125\t2.459623',
    '101st x (m)\t2.826376\t3.440521\t-7.405859\t4.359746\t3.562074\t4.402398',
    '101st y (m)\t2.898113\t5.673043\t5.347815\t1.881463\t4.931520\t6.227856',
    '151st x (m)\t-9.922815\t8.011180\t-7.567440\t8.475297\t6.368696\t3.951199',
    '151st y (m)\t10.865581\t6.701703\t2.413245\t1.031091\t2.990457\t7.054687',
    '201st x (m)\t1.804523\t8.118303\t9.721138\t9.421706\t8.390546\t4.370043',
    '201st y (m)\t4.585141\t6.592432\t10.622660\t9.301674\t7.479327\t7.478716',
    'Tail x (m)\t10.712042\t9.045155\t1.392857\t4.215308\t6.153372\t5.234259',
    'Tail y (m)\t-5.337796\t7.335988\t10.976816\t7.410747\t3.277765\t1.823229',
    '',
    'Table 2. Velocity of some handles at particular times',
    '\t0 s\t60 s\t120 s\t180 s\t240 s\t300 s',
    'head (m/s)\t0\t1\t1\t1\t1\t1',
    '1 st (m/s)\t0\t0.999376\t0.999225\t0.999046\t0.998701\t0.998103',
    '51 st (m/s)\t0\t0.999206\t0.999000\t0.998761\t0.998399\t0.997499',
    '101 st (m/s)\t0\t0.998983\t0.999058\t0.998395\t0.998193\t0.997130',
    '151 st (m/s)\t0\t0.998874\t0.998896\t0.998436\t0.997929\t0.996829',
    '201 st (m/s)\t0\t0.998896\t0.998778\t0.998410\t0.997771\t0.996587',
    'Tail (back) (m/s)\t0\t0.998833\t0.998781\t0.998434\t0.997766\t0.996478',
    '',
    'Table 3. Optimal solutions for circular arcs',
    '\tfirst circular arc\tsecond circular arc',
    'Coordinates of the center of the circle (x, y)\t(-0.76, -1.3057)\t(1.7359, 2.4484)',
    'Radius (m)\t' + _cells('arc1_radius_m', 'arc2_radius_m'),
    'Radian difference of the arc (rad)\t' + _cells('arc1_sweep_rad', 'arc2_sweep_rad'),
    'Arc length of the arc (m)\t' + _cells('arc1_length_m', 'arc2_length_m'),
    'Total length of the two arcs (m)\t' + _cells('s_curve_total_m') + '\t',
    '',
])


def tables():
    """Return the paper's Tables 1-3 as printed: {1: PaperTable, 2: ..., 3: ...}."""
    return parse_tables(_PRINTED)


def tables_json(found):
    """Return ``parse_tables`` output as the JSON text of tests/data/paper_tables.json."""
    parts = []
    for n, t in sorted(found.items()):
        rows = ',\n'.join('   ' + json.dumps([label, list(cells)], ensure_ascii=False)
                          for label, cells in t.rows)
        parts.append(' %s: {"title": %s, "columns": %s, "rows": [\n%s]}' % (
            json.dumps(str(n)), json.dumps(t.title), json.dumps(list(t.columns)), rows))
    return '{\n' + ',\n'.join(parts) + '\n}\n'


def main(argv=None):
    """Print the tables parsed from the paper's text file ``argv[0]`` as JSON."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print('usage: python -m dragon_report.paper_values PAPER.txt', file=sys.stderr)
        return 2
    with open(argv[0], encoding='utf-8') as handle:
        sys.stdout.write(tables_json(parse_tables(handle.read())))
    return 0


if __name__ == '__main__':
    sys.exit(main())
