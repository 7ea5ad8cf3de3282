"""`report.html` of a review: one self-contained page (no file or network access: the plots are
PNGs inlined as base64, the style and the few lines of script are inline).

- The fleet table, one row per bag, headings in words with their units: the dives, worst first
  (smallest value of the first threshold's key), then the failed bags, whose rows a checkbox
  hides; any column sorts on a click of its heading (again: the other way), and
  `report.html#sort=COLUMN` (`#sort=-COLUMN`: descending) opens sorted. The table scrolls
  sideways inside the page when it is wider than the window; error lines wrap.
- Per dive, for the `plots` worst dives: its numbers and its measures over time, water beside
  air, saturated stretches shaded, the worst moment marked (the PNG `finish_bag` drew,
  `bag.plot`); every dive's PNG is in the output folder beside its Parquet table.
"""
import base64
import datetime
import html
import math
from pathlib import Path

from .review_summary import below_column, key_text

STYLE = '''
body { font-family: sans-serif; margin: 1.5em; color: #222; }
div.fleet { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: right; }
th { background: #e8eef8; cursor: pointer; position: sticky; top: 0; font-weight: 600;
     min-width: 4em; max-width: 9em; vertical-align: bottom; }
td.text { text-align: left; }
td.error { text-align: left; min-width: 18em; max-width: 36em; overflow-wrap: anywhere; }
table.hide-failed tr.failed { display: none; }
code { overflow-wrap: anywhere; }
tr.failed td { background: #fbe3e3; }
tr.saturated td.worst { background: #fff1d6; }
section { margin-top: 2em; border-top: 1px solid #bbb; }
img { max-width: 100%; }
img.broken { outline: 3px solid red; }
'''

# Sorts the fleet table by a heading's column: numbers as numbers, empty cells last.
SCRIPT = '''
(function () {
  var table = document.getElementById('fleet');
  var body = table.tBodies[0];
  function sortBy(column, descending) {
    var rows = Array.prototype.slice.call(body.rows);
    function key(row) { return row.cells[column].getAttribute('data-v'); }
    rows.sort(function (a, b) {
      var x = key(a), y = key(b);
      if (x === '' || y === '') { return (x === '') - (y === ''); }
      var nx = parseFloat(x), ny = parseFloat(y);
      var order = (isNaN(nx) || isNaN(ny)) ? x.localeCompare(y) : nx - ny;
      return descending ? -order : order;
    });
    rows.forEach(function (row) { body.appendChild(row); });
    table.setAttribute('data-sorted', table.tHead.rows[0].cells[column].id +
                       (descending ? ':descending' : ':ascending'));
  }
  Array.prototype.forEach.call(table.tHead.rows[0].cells, function (cell, column) {
    cell.addEventListener('click', function () {
      var now = table.getAttribute('data-sorted') || '';
      sortBy(column, now === cell.id + ':ascending');
    });
  });
  var wanted = /[#&]sort=(-?)([\\w-]+)/.exec(window.location.hash);
  if (wanted) {
    var cell = document.getElementById('col-' + wanted[2]);
    if (cell) { sortBy(cell.cellIndex, wanted[1] === '-'); }
  }
  var failed = document.getElementById('show-failed');
  if (failed) {
    failed.addEventListener('change', function () {
      table.className = failed.checked ? '' : 'hide-failed';
    });
  }
  Array.prototype.forEach.call(document.images, function (image) {
    image.addEventListener('error', function () { image.className = 'broken'; });
  });
})();
'''


def _missing(value):
    return value is None or (isinstance(value, float) and math.isnan(value))


def _seconds_text(stamp_ns):
    """A header stamp for people: UTC date and time when it looks like one, else seconds."""
    if _missing(stamp_ns):
        return ''
    seconds = stamp_ns / 1e9
    if seconds > 1e8:          # after 1973: wall-clock time, not a simulation clock
        moment = datetime.datetime.fromtimestamp(seconds, datetime.UTC)
        return moment.strftime('%Y-%m-%d %H:%M:%S UTC')
    return f'{seconds:.3f} s'


def key_words(key):
    """A `model.outputs` key in words with its unit (HTML): 'guaranteed acceleration in water
    (m/s²)'."""
    words, unit = key_text(key)
    return html.escape(words) + (f' ({_unit(unit)})' if unit else '')


def _unit(unit):
    return html.escape(unit).replace(')^m', ')<sup>m</sup>')


def _number(value, digits=4):
    return '' if _missing(value) else f'{value:.{digits}g}'


def _table_columns(thresholds):
    """(id, heading, cell(row) -> (sort value, text, css class))."""
    def plain(key, digits=4):
        return lambda row: (row.get(key), _number(row.get(key), digits), '')

    def worst_after(row):
        if _missing(row.get('worst/stamp')) or _missing(row.get('start')):
            return None, '', ''
        after = (row['worst/stamp'] - row['start']) / 1e9
        return after, f'{after:.2f}', ''

    columns = [
        ('dive', 'dive', lambda row: (row['name'], f'<a href="#dive-{html.escape(row["name"])}">'
                                      f'{html.escape(row["name"])}</a>', 'text')),
        ('status', 'status', lambda row: (row['status'], html.escape(row['status']), 'text')),
        ('start', 'start (UTC)', lambda row: (row.get('start'), _seconds_text(row.get('start')),
                                              'text')),
        ('duration', 'duration (s)', plain('duration', 5)),
        ('samples', 'samples', lambda row: (row.get('samples'), _number(row.get('samples'), 12),
                                            '')),
        ('rejected', 'rejected messages', lambda row: (row.get('rejected'),
                                                       _number(row.get('rejected'), 12), '')),
        ('saturated-water', 'time saturated in water (s)', plain('seconds_saturated/water')),
        ('saturated-air', 'time saturated in air (s)', plain('seconds_saturated/air')),
    ]
    for k, (key, value) in enumerate(thresholds):
        words, unit = key_text(key)
        columns.append((f'below-{k}', f'time with {html.escape(words)} &lt; {value:g} '
                                      f'{_unit(unit)} (s)',
                        plain(below_column(key, value))))
    columns += [
        ('worst', f'worst {key_words(thresholds[0][0])}',
         lambda row: (row.get('worst/value'), _number(row.get('worst/value')), 'worst')),
        ('worst-at', 'worst at (s into the dive)', worst_after),
        ('error', 'error', lambda row: (row.get('error') or '',
                                        html.escape(row.get('error') or ''), 'error')),
    ]
    return columns


def worst_first(rows):
    """The dives by their worst value (smallest first), then the failed bags, in a stable
    order."""
    def key(item):
        index, row = item
        if row['status'] != 'ok':
            return (1, 0.0, index)
        value = row.get('worst/value')
        return (0, math.inf if _missing(value) else value, index)
    return [row for _, row in sorted(enumerate(rows), key=key)]


def _fleet_table(rows, thresholds):
    columns = _table_columns(thresholds)
    head = ''.join(f'<th id="col-{cid}">{heading}</th>' for cid, heading, _ in columns)
    lines = []
    for row in rows:
        cells = []
        for _, _, cell in columns:
            value, text, css = cell(row)
            sort_value = '' if _missing(value) else html.escape(str(value))
            cells.append(f'<td class="{css}" data-v="{sort_value}">{text}</td>')
        css = 'failed' if row['status'] != 'ok' else (
            'saturated' if (row.get('seconds_saturated/water') or 0) > 0 else '')
        lines.append(f'<tr class="{css}" data-bag="{html.escape(row["path"])}">'
                     f'{"".join(cells)}</tr>')
    return (f'<div class="fleet"><table id="fleet"><thead><tr>{head}</tr></thead><tbody>\n'
            + '\n'.join(lines) + '\n</tbody></table></div>')


def _dive_section(row, out_dir, with_plot):
    name = html.escape(row['name'])
    facts = [f'<code>{html.escape(row["path"])}</code>']
    if row['status'] != 'ok':
        facts.append(f'error: {html.escape(row.get("error") or "")}')
    else:
        facts.append(f'{row["samples"]} samples over {_number(row.get("duration"), 5)} s from '
                     f'{_seconds_text(row.get("start"))}, {row.get("rejected", 0)} messages '
                     f'rejected; worst {key_words(row.get("worst/key") or "")}: '
                     f'{_number(row.get("worst/value"))}')
        if row.get('duplicate_of'):
            facts.append(f'same inputs as <code>{html.escape(row["duplicate_of"])}</code>')
        if row.get('plans') is not None:
            facts.append(f'{row["plans"]} recorded plans, {row.get("infeasible_plans") or 0} not '
                         'feasible in water' + ''.join(
                             f'<br>&nbsp;&nbsp;{html.escape(line)}'
                             for line in (row.get('infeasible_plan_list') or '').splitlines()
                             if line))
    body = '<br>'.join(facts)
    if row['status'] == 'ok':
        if with_plot:
            png = Path(out_dir, row['name'] + '.png')
            data = base64.b64encode(png.read_bytes()).decode('ascii')
            body += (f'<br><img alt="measures over time of {name}" '
                     f'src="data:image/png;base64,{data}">')
        else:
            body += f'<br>plot: <code>{name}.png</code> in the output folder'
    return f'<section id="dive-{name}"><h2>{name}</h2><p>{body}</p></section>'


def _failed_filter(failed):
    if not failed:
        return ''
    return (f'<label><input type="checkbox" id="show-failed" checked> show the {failed} '
            f'failed bag{"s" if failed > 1 else ""}</label>')


def write_report(path, rows, out_dir, arm, thresholds, plots):
    """Write the page for the summary `rows` (PNGs read from `out_dir`) to `path`."""
    ordered = worst_first(rows)
    failed = sum(row['status'] != 'ok' for row in rows)
    limits = ', '.join(f'{key_words(k)} &lt; {v:g}' for k, v in thresholds)
    sections, plotted = [], 0
    for row in ordered:
        with_plot = row['status'] == 'ok' and plotted < plots
        plotted += with_plot
        sections.append(_dive_section(row, out_dir, with_plot))
    page = f'''<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>uwarm-manip review: {len(rows)} dives, arm {html.escape(arm.name)}</title>
<style>{STYLE}</style></head>
<body>
<h1>Review of {len(rows)} dives &mdash; arm {html.escape(arm.name)}</h1>
<p id="counts">{len(rows) - failed} reviewed, {failed} failed. Thresholds: {limits}.
Times hold each sample until the next one. Click a heading to sort.
{_failed_filter(failed)}</p>
{_fleet_table(ordered, thresholds)}
{''.join(sections)}
<script>{SCRIPT}</script>
</body></html>
'''
    Path(path).write_text(page, encoding='utf-8')
