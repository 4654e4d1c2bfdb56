"""
Markdown table rows and cells, shared by summary.md, its graph section and the paper comparison.

``row(*cells)`` is one row (a '|' inside a cell is written '/' so it cannot split the table);
``head(*cells)`` the header row and its rule; ``fmt`` and ``f6`` write numbers into cells.
"""

__all__ = ['f6', 'fmt', 'head', 'row']


def row(*cells):
    """Return one markdown table row of ``cells`` (a '|' in a cell becomes '/')."""
    # A '|' inside a cell (an error message...) would split the markdown table.
    return '| ' + ' | '.join(str(c).replace('|', '/') for c in cells) + ' |'


def head(*cells):
    """Return a table's header row and its rule."""
    return [row(*cells), row(*(['---'] * len(cells)))]


def fmt(value, digits=6, unit=''):
    """Write a float to ``digits`` decimals, anything else as text, None as 'not found'."""
    if value is None:
        return 'not found'
    if isinstance(value, float):
        return ('%.*f' % (digits, value)) + (' ' + unit if unit else '')
    return str(value) + (' ' + unit if unit else '')


def f6(value):
    """Format to 6 decimals without a '-0.000000'."""
    text = '%.6f' % value
    return '0.000000' if text == '-0.000000' else text
