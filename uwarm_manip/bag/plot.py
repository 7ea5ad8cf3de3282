"""PNG plot of the measures over time, water beside air: the guaranteed acceleration (the figure
a pilot can use) first, saturated stretches shaded (and named in the legend only when there are
any), the worst moment marked; the time axis in seconds from the first sample, whose wall-clock
date and time (UTC) the axis label gives when the stamps are wall-clock time.

Memory stays bounded whatever the bag's length: `SeriesKeeper` keeps at most `max_points`
samples per series (when full it drops every other kept sample and doubles its stride), and
saturated stretches are kept exactly as (start, end) intervals, merged when closer than the
plot can show.
"""

from typing import Any

import numpy as np

from ..model.outputs import BY_KEY, MEDIA

# One colour per medium in every figure of the package (plots, report, paper figures).
MEDIUM_COLOURS = {'water': '#1f5fd6', 'air': '#e07b10'}
# The plotted keys of the table of outputs ({medium}: each medium), top to bottom: the figure a
# pilot can use first.
GUARANTEED = '{medium}/capability/guaranteed_acceleration'
INERTIA_ONLY = '{medium}/inertia_only/measure'
PANELS = ((GUARANTEED, 'guaranteed acceleration,\ncapability (m/s$^2$)'),
          ('{medium}/scaled/measure', 'scaled measure\n(m/s$^2$)$^m$'),
          (INERTIA_ONLY, 'inertia-only = shifted\nmeasure (m/s$^2$)$^m$'),
          ('{medium}/scaled/min_acceleration', 'min acceleration,\nscaled (m/s$^2$)'))
SHADED = '{medium}/scaled/saturated'      # the flag whose stretches are shaded
PLOT_DPI = 110         # 1100 x 1155 pixels
WALL_CLOCK_S = 1e8      # stamps beyond this (after 1973) are wall-clock time, not a sim clock


def _column(medium, panel):
    """The scalar key of `panel` (a PANELS or SHADED pattern) for `medium`; KeyError if the
    table of outputs has no such scalar."""
    return BY_KEY[panel.format(medium=medium)].key


class SeriesKeeper:
    """Decimated time series of the plotted columns plus exact saturated intervals."""

    def __init__(self, max_points=20000, max_intervals=2000):
        self.max_points = max_points
        self.max_intervals = max_intervals
        self.stride = 1
        self._seen = 0
        self.time = np.empty(0)
        self.values = {_column(m, p): np.empty(0) for m in MEDIA for p, _ in PANELS}
        self.saturated: dict[str, list[list[float]]] = {m: [] for m in MEDIA}  # [start, end] s
        self._open: dict[str, list[float] | None] = {m: None for m in MEDIA}  # open one

    def add(self, stamp_ns, columns):
        """Append one chunk (stamps in ns, `model.outputs.scalar_columns` of it)."""
        seconds = np.asarray(stamp_ns, dtype=np.int64) / 1e9
        keep = (np.arange(self._seen, self._seen + len(seconds)) % self.stride) == 0
        self._seen += len(seconds)
        self.time = np.concatenate([self.time, seconds[keep]])
        for name in self.values:
            self.values[name] = np.concatenate([self.values[name],
                                                np.asarray(columns[name], float)[keep]])
        while len(self.time) > self.max_points:
            self.stride *= 2
            self.time = self.time[::2]
            for name in self.values:
                self.values[name] = self.values[name][::2]
        for medium in MEDIA:
            self._intervals(medium, seconds,
                            np.asarray(columns[_column(medium, SHADED)], dtype=bool))

    def _intervals(self, medium, seconds, flags):
        """Extend the saturated intervals with one chunk: a stretch runs from its first
        saturated sample to the first unsaturated one after it (or the last sample)."""
        current = self._open[medium]
        previous = np.concatenate([[current is not None], flags[:-1]])
        for k in np.flatnonzero(flags != previous):
            if flags[k]:
                current = [seconds[k], seconds[k]]
            else:
                assert current is not None      # a flag falls only after it rose
                current[1] = seconds[k]
                self._close(medium, current)
                current = None
        if current is not None and len(seconds):
            current[1] = seconds[-1]
        self._open[medium] = current

    def _close(self, medium, interval):
        stretches = self.saturated[medium]
        stretches.append(interval)
        if len(stretches) > self.max_intervals:    # merge neighbours closest in time
            gaps = np.array([b[0] - a[1] for a, b in zip(stretches, stretches[1:])])
            limit = np.median(gaps)
            merged = [stretches[0]]
            for item in stretches[1:]:
                if item[0] - merged[-1][1] <= limit:
                    merged[-1] = [merged[-1][0], item[1]]
                else:
                    merged.append(item)
            self.saturated[medium] = merged

    def stretches(self, medium):
        """Saturated [start, end] intervals (s), the still open one included."""
        out = list(self.saturated[medium])
        still_open = self._open[medium]
        if still_open is not None:
            out.append(list(still_open))
        return out


def time_origin_text(t0):
    """The time axis's origin `t0` (s) in words: a UTC date and time for wall-clock stamps."""
    if t0 > WALL_CLOCK_S:
        import datetime
        moment = datetime.datetime.fromtimestamp(t0, datetime.UTC)
        return moment.strftime('%Y-%m-%d %H:%M:%S.%f')[:-3] + ' UTC'
    return f't0 = {t0:.3f} s'


def _shade(axis, stretches, t0, colour, label):
    """Shade the [start, end] `stretches` (s; t0 subtracted) of `axis` full height, `label`d in
    the legend (none: no entry): the first by `axvspan`, the others as the same Rectangles
    added as artists and the x data limits widened once to them all. `axvspan` would widen the
    limits patch by patch and so re-run the autoscale each time: 1.7 of the 2.4 s a plot of 442
    stretches took. (Its limits pass through display coordinates and may differ from these in
    the last bit; the PNGs are compared byte for byte in test/test_review_looks.py.)"""
    from matplotlib.patches import Rectangle
    if not stretches:
        return
    spans = [(start - t0, max(end, start) - t0) for start, end in stretches]
    axis.axvspan(*spans[0], color=colour, alpha=0.15, lw=0, label=label)
    grid = axis.get_xaxis_transform(which='grid')       # axvspan's: x data, y the axes' height
    for low, high in spans[1:]:
        axis.add_artist(Rectangle((low, 0), high - low, 1, color=colour, alpha=0.15, lw=0,
                                  transform=grid))
    axis.update_datalim([(low, 0.0) for low, _ in spans] + [(high, 0.0) for _, high in spans],
                        updatey=False)


def write_plot(keeper, path, title, metadata=None, worst=None):
    """Render the kept series to a PNG at `path` (any name; format forced to PNG); `metadata`:
    {key: text} written as the PNG's text chunks; `worst`: (stamp s, text) of the worst moment,
    marked on every panel.

    Drawn once and encoded as `savefig` encodes it (the same bytes): `savefig` draws a figure
    with a layout engine twice, the first time only to lay it out (0.3-0.4 of the 1.3-2 s a plot
    of 442 saturated stretches took)."""
    from matplotlib import image, pyplot
    text: dict[str, Any] = {'Software': None, **(metadata or {})}     # None: no version
    figure = plot_figure(keeper, title, worst)
    try:
        figure.set_dpi(PLOT_DPI)
        figure.canvas.draw()            # the layout, then the drawing
        image.imsave(path, figure.canvas.buffer_rgba(), format='png', origin='upper',
                     dpi=PLOT_DPI, metadata=text)
    finally:
        pyplot.close(figure)


def plot_figure(keeper, title, worst=None):
    """The figure of `write_plot` (a pyplot figure: close it)."""
    import matplotlib  # deferred: ~0.3 s to import, paid only when a plot is asked for
    matplotlib.use('Agg')
    from matplotlib import pyplot

    t0 = keeper.time[0] if len(keeper.time) else 0.0
    figure, axes = pyplot.subplots(len(PANELS), 1, sharex=True, figsize=(10, 10.5),
                                   constrained_layout=True)
    for axis, (panel, label) in zip(axes, PANELS):
        for medium in MEDIA:
            colour = MEDIUM_COLOURS[medium]
            axis.plot(keeper.time - t0, keeper.values[_column(medium, panel)], color=colour,
                      lw=1.2, label=medium)
            if panel != INERTIA_ONLY:
                _shade(axis, keeper.stretches(medium), t0, colour, f'{medium} saturated')
        if panel == GUARANTEED:        # below 0: zero acceleration is unreachable
            axis.axhline(0.0, color='k', lw=0.8)
        if worst is not None:
            axis.axvline(worst[0] - t0, color='#c00000', lw=1.0, ls='--',
                         label=worst[1] if axis is axes[0] else None)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
        axis.legend(loc='best', fontsize=8)
    axes[-1].set_xlabel(f'time since the first sample (s); first sample at '
                        f'{time_origin_text(t0)}')
    if keeper.stride > 1:
        title += f' (every {keeper.stride}th sample drawn)'
    axes[0].set_title(title)
    return figure
