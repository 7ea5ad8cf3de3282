"""What a newcomer sees of `review` (issue 23): report.html's fleet table (headings in words
with units, the dives first and the failed bags after them behind a filter, errors in a column
that wraps, a table that scrolls inside the page) and the plots (the guaranteed acceleration
first, the first sample's date and time instead of a raw epoch, "saturated" in the legend only
when something saturates, the worst moment marked, one colour per medium in every figure).

The looks themselves were checked in headless Chromium at 1,400 px and at a phone's width
(500 px, headless Chromium's narrowest; docs/bags.md); here what makes them: the page's HTML
through the standard parser and the figures' own artists."""
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from bag_fixtures import PAPER_ARM

from uwarm_manip.apps import capability_figure, paper_figures
from uwarm_manip.apps.review_report import worst_first, write_report
from uwarm_manip.apps.review_tasks import PLOT_POINTS
from uwarm_manip.bag import plot
from uwarm_manip.bag.plot import MEDIUM_COLOURS, SeriesKeeper, plot_figure, time_origin_text
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import MEDIA
from uwarm_manip.model.outputs import KEYS

THRESHOLDS = (('water/capability/guaranteed_acceleration', 0.5), ('air/scaled/measure', 20.0))


def rows():
    ok = [{'path': f'/d/dive{k}.mcap', 'name': f'dive{k}', 'status': 'ok', 'samples': 10,
           'duration': 1.0, 'start': 1_700_000_000 * 10**9, 'rejected': 0,
           'worst/key': THRESHOLDS[0][0], 'worst/value': value,
           'worst/stamp': 1_700_000_000 * 10**9 + 5 * 10**8}
          for k, value in enumerate([3.0, -2.0, 1.0])]
    failed = {'path': '/d/bad.mcap', 'name': 'bad', 'status': 'error',
              'error': '/d/bad.mcap: not a readable bag ' + 'x' * 300}
    return [ok[0], failed, ok[1], ok[2]]


class Page(HTMLParser):
    def __init__(self, text):
        super().__init__()
        self.headings, self.bags, self.cells, self.inputs, self.divs = {}, [], [], [], []
        self._heading = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == 'th':
            self._heading = attrs['id']
            self.headings[self._heading] = ''
        elif tag == 'tr' and 'data-bag' in attrs:
            self.bags.append((attrs['data-bag'], attrs.get('class')))
        elif tag == 'td':
            self.cells.append(attrs.get('class'))
        elif tag == 'input':
            self.inputs.append(attrs)
        elif tag == 'div':
            self.divs.append(attrs.get('class'))

    def handle_endtag(self, tag):
        if tag == 'th':
            self._heading = None

    def handle_data(self, data):
        if self._heading:
            self.headings[self._heading] += data


def test_the_fleet_table_shows_the_dives_first_in_words_with_units(tmp_path):
    path = tmp_path / 'report.html'
    write_report(path, rows(), str(tmp_path), load_arm(PAPER_ARM), THRESHOLDS, plots=0)
    page = Page(path.read_text())
    assert [bag for bag, _ in page.bags] == ['/d/dive1.mcap', '/d/dive2.mcap', '/d/dive0.mcap',
                                             '/d/bad.mcap']
    assert [bag for bag, _ in page.bags] == [r['path'] for r in worst_first(rows())]
    assert page.bags[-1][1] == 'failed'
    assert page.headings['col-worst'] == 'worst guaranteed acceleration in water (m/s²)'
    assert page.headings['col-below-0'] == ('time with guaranteed acceleration in water < 0.5 '
                                            'm/s² (s)')
    assert page.headings['col-below-1'] == 'time with scaled measure in air < 20 (m/s²)m (s)'
    assert page.headings['col-saturated-water'] == 'time saturated in water (s)'
    for heading in page.headings.values():
        assert not any(key in heading for key in KEYS), heading
    assert page.cells.count('error') == 4                  # the error column wraps (its CSS)
    assert 'fleet' in page.divs                             # scrolls inside the page
    assert [i['id'] for i in page.inputs] == ['show-failed']
    text = path.read_text()
    assert re.search(r'td\.error \{[^}]*overflow-wrap: anywhere', text)
    assert 'name="viewport"' in text


def keeper(saturate):
    kept = SeriesKeeper(PLOT_POINTS)
    t = np.arange(200)
    columns = {key: np.sin(t / 20.0) for key in KEYS}
    for medium in MEDIA:
        columns[f'{medium}/scaled/saturated'] = (t > 150) if saturate else np.zeros(200, bool)
    kept.add(1_700_000_000 * 10**9 + t * 10**7, columns)
    return kept


@pytest.mark.parametrize('saturate', [False, True])
def test_the_plot_leads_with_the_guaranteed_acceleration_and_says_the_date(saturate):
    from matplotlib import pyplot
    figure = plot_figure(keeper(saturate), 'arm: dive', worst=(1_700_000_001.0, 'worst x'))
    try:
        axes = figure.axes
        assert axes[0].get_ylabel().startswith('guaranteed acceleration')
        assert axes[-1].get_xlabel() == ('time since the first sample (s); first sample at '
                                         '2023-11-14 22:13:20.000 UTC')
        labels = [t.get_text() for a in axes for t in a.get_legend().get_texts()]
        assert any('saturated' in label for label in labels) == saturate
        assert 'worst x' in [t.get_text() for t in axes[0].get_legend().get_texts()]
        marks = [line for line in axes[1].get_lines() if line.get_linestyle() == '--']
        assert [line.get_xdata()[0] for line in marks] == [pytest.approx(1.0)]
        colours = {line.get_label(): line.get_color() for line in axes[0].get_lines()}
        assert colours['water'] == MEDIUM_COLOURS['water']
        assert colours['air'] == MEDIUM_COLOURS['air']
    finally:
        pyplot.close(figure)


def test_the_plot_is_what_axvspan_per_stretch_and_savefig_draw(tmp_path, monkeypatch):
    """write_plot adds the saturated stretches without axvspan's per-patch autoscale and draws
    the figure once: its PNG is, byte for byte, the one of axvspan per stretch and savefig
    (many stretches, one of a single sample at the very end, decimated curves)."""
    from matplotlib import pyplot
    kept = SeriesKeeper(500)
    t = np.arange(3000)
    columns = {key: np.cos(t / 37.0) * (1 + (t % 7)) for key in KEYS}
    columns['water/scaled/saturated'] = np.sin(t / 9.0) > 0.6
    columns['air/scaled/saturated'] = (t % 101 < 13) | (t == 2999)
    kept.add(1_700_000_000 * 10**9 + t * 2 * 10**6, columns)
    assert kept.stride > 1 and len(kept.stretches('water')) > 50
    assert kept.stretches('air')[-1][0] == kept.stretches('air')[-1][1]
    plot.write_plot(kept, tmp_path / 'fast.png', 'arm: dive', {'k': 'v'}, (1_700_000_002.5, 'w'))

    def axvspans(axis, stretches, t0, colour, label):
        for k, (start, end) in enumerate(stretches):
            axis.axvspan(start - t0, max(end, start) - t0, color=colour, alpha=0.15, lw=0,
                         label=label if k == 0 else None)
    monkeypatch.setattr(plot, '_shade', axvspans)
    figure = plot_figure(kept, 'arm: dive', (1_700_000_002.5, 'w'))
    figure.savefig(tmp_path / 'plain.png', format='png', dpi=110,
                   metadata={'Software': None, 'k': 'v'})
    pyplot.close(figure)
    assert (tmp_path / 'fast.png').read_bytes() == (tmp_path / 'plain.png').read_bytes()


def test_a_simulation_clock_stays_in_seconds():
    assert time_origin_text(12.5) == 't0 = 12.500 s'


def test_one_colour_per_medium_in_every_figure():
    """The paper figures drew water red and air blue, the plots blue and orange."""
    for medium in MEDIA:
        assert paper_figures.STYLE[medium]['color'] == MEDIUM_COLOURS[medium]
        assert capability_figure.MEDIUM_STYLE[medium]['color'] == MEDIUM_COLOURS[medium]
