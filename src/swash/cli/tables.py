"""Tables for people that never cut a number, whatever the terminal's width.

rich fits a table to the console by shrinking its columns, and a cell narrower than one of its
words loses the end of it ("-949.8…"). Here every column is given at least its longest word
(a number is one word) and the room left is shared in proportion to what each column could
use; a table that cannot fit even so is printed as a narrower one, one record per row
(header and value side by side).
"""

from __future__ import annotations

from rich import box
from rich.console import Console
from rich.measure import Measurement
from rich.table import Table


def _widths(console: Console, table: Table) -> list[tuple[int, int, int]]:
    """(least, body, most) width of each column in cells, padding included: its longest word, its values
    unwrapped, and its header unwrapped too."""
    _, right, _, left = table.padding
    options = console.options

    def measure(cells) -> tuple[int, int]:
        sizes = [Measurement.get(console, options, cell) for cell in cells] or [Measurement(1, 1)]
        return max(m.minimum for m in sizes), max(m.maximum for m in sizes)

    out = []
    for column in table.columns:
        word, body = measure(list(column.cells))
        head_word, head = measure([column.header]) if table.show_header else (1, 1)
        least = max(word, head_word)
        out.append((least + left + right, max(least, body) + left + right, max(least, body, head) + left + right))
    return out


def _borders(table: Table) -> int:
    if table.box is None:
        return 0
    return (2 if table.show_edge else 0) + len(table.columns) - 1


def _share(low: list[int], high: list[int], room: int) -> list[int]:
    """Widths from ``low`` toward ``high``, the room beyond sum(low) shared in proportion to what each wants."""
    spare, wants = room - sum(low), [h - lo for lo, h in zip(low, high)]
    total = sum(wants)
    return [lo + (spare * want // total if total else 0) for lo, want in zip(low, wants)]


def _fitted(console: Console, table: Table) -> bool:
    """Give each column a width of at least its longest word within the console, its values unwrapped
    before its header; False when even the longest words do not fit."""
    widths = _widths(console, table)
    least, body, most = ([w[i] for w in widths] for i in range(3))
    room = console.width - _borders(table)
    if sum(most) <= room:
        return True
    if sum(least) > room:
        return False
    chosen = _share(body, most, room) if sum(body) <= room else _share(least, body, room)
    _, right, _, left = table.padding
    for column, width in zip(table.columns, chosen):
        column.width = width - left - right
    return True


def records(table: Table) -> Table:
    """The table as one record per row: each column's header beside its value."""
    narrow = Table(title=table.title, show_header=False, box=box.SIMPLE)
    narrow.add_column("", justify="left")
    narrow.add_column("", justify="right")
    headers = [column.header for column in table.columns]
    rows = list(zip(*(list(column.cells) for column in table.columns)))
    for i, row in enumerate(rows):
        for header, cell in zip(headers, row):
            narrow.add_row(header, cell, end_section=header is headers[-1] and i < len(rows) - 1)
    return narrow


def print_table(console: Console, table: Table) -> None:
    """Print ``table`` on ``console`` with every word and number whole (module doc); a word wider than
    the console itself (a long path) is folded onto the next line, never cut."""
    if not _fitted(console, table):
        table = records(table)
        if not _fitted(console, table):
            for column in table.columns:
                column.overflow = "fold"
    console.print(table)
