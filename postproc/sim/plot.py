"""Plots of simulated and measured runs (matplotlib and plotly, imported only in here).

``repost analyze --plot`` / ``repost compare --plot`` draw a backplot (the tool
path coloured by predicted speed, :mod:`.plot_path`; in ``compare`` A and B side
by side and a map of where B saves time) over the signal panels
(:mod:`.plot_signals`: speed, axis acceleration and jerk with the profile's
limits, tracking error, B - A) and the paper's Fig. 8 panels (segment length and
corner angle).  ``measured`` keeps Fig. 10 / Fig. 11.  The output type follows the
file suffix: ``.png``, ``.svg``, ``.pdf`` (matplotlib) or ``.html`` (interactive,
plotly offline, :mod:`.plot_html`).  Without the library the suffix needs,
:func:`check_output` fails with RP614 naming ``pip install "repost[plot]"``.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..errors import Code, ReposError

FORMATS = (".png", ".svg", ".pdf", ".html")
_MAX_POINTS = 4000
_AXES = ("x", "y", "z")
X_MODES = ("length", "time")


def _have(module: str) -> bool:
    import importlib.util
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):          # a broken or blocked install
        return False


def check_output(out: str | Path, html_lib: str = "plotly") -> Path:
    """The plot path, after checking its type and that its plotting library is installed
    (``html_lib``: what draws ``.html``; ``plot_measured`` writes it with matplotlib)."""
    p = Path(out)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"--plot {out}: unsupported plot type {p.suffix or '(none)'}",
                         file="<--plot>", hint="use .png, .svg, .pdf or .html")
    lib = html_lib if suffix == ".html" else "matplotlib"
    if not _have(lib):
        raise ReposError(Code.PLOTTING_NOT_INSTALLED, f"--plot {out}: {lib} is not installed",
                         file="<--plot>", hint='pip install "repost[plot]"')
    return p


def _figure(rows: int, cols: int = 1, height: float = 2.2):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, max(3.0, height * rows)), layout="constrained")
    axs = fig.subplots(rows, cols, squeeze=False)
    return fig, axs


def save(fig, out: str | Path) -> Path:
    """Write the matplotlib ``fig`` to ``out`` in the format its suffix names."""
    p = check_output(out, html_lib="matplotlib")
    suffix = p.suffix.lower()
    try:
        if suffix == ".html":
            import html
            buf = io.StringIO()
            fig.savefig(buf, format="svg")
            p.write_text("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>"
                         f"{html.escape(p.stem)}</title></head><body>\n{buf.getvalue()}\n"
                         "</body></html>\n", encoding="utf-8")
        else:
            fig.savefig(p, format=suffix[1:], dpi=100)
    except OSError as exc:
        raise ReposError(Code.OUTPUT_NOT_WRITTEN, f"plot could not be written: {exc.strerror}", file=str(p)) from None
    return p


def _thin(*arrays):
    """Decimate to about ``_MAX_POINTS`` samples keeping each bucket's extremes.

    Per bucket the arg-min and arg-max of every column of every array after the
    first (the abscissa) are kept, so spikes (corner jerk) survive.
    """
    n = arrays[0].shape[0]
    if n <= _MAX_POINTS:
        return arrays
    buckets = max(1, _MAX_POINTS // 8)
    edges = np.linspace(0, n, buckets + 1).astype(np.int64)
    size = int(np.max(np.diff(edges)))
    pad = np.minimum(edges[:-1, None] + np.arange(size)[None, :],
                     np.maximum(edges[1:, None] - 1, edges[:-1, None]))
    keep = [edges[:-1], np.full(1, n - 1)]
    for a in arrays[1:] or arrays[:1]:
        cols = a.reshape(n, -1)
        for c in range(cols.shape[1]):
            block = cols[pad, c]
            keep.append(pad[np.arange(buckets), np.argmin(block, axis=1)])
            keep.append(pad[np.arange(buckets), np.argmax(block, axis=1)])
    idx = np.unique(np.concatenate(keep))
    return tuple(a[idx] for a in arrays)


def _name(path) -> str:
    return os.path.basename(str(path)) if path else ""


def _views(sims) -> list[str]:
    from .plot_data import z_moves
    return ["XY", "XZ", "YZ"] if any(z_moves(s) for s in sims) else ["XY"]


def _speed_norm(sims):
    """Colour scale 0 .. the highest programmed feed (capped at the profile's max feed)."""
    from matplotlib.colors import Normalize
    from .plot_data import top_feed_mm_s
    return Normalize(0.0, max(top_feed_mm_s(s) for s in sims))


def _signal_rows(fig, gs, runs, x: str, compare: bool):
    from . import plot_signals as ps
    servo = any(t.tracking_error_mm is not None for _, t, _ in runs)
    names = ["speed"] + (["diff"] if compare else []) + ["accel", "jerk"] + \
        (["track"] if servo else []) + ["seglen", "angle"]
    axs = {}
    first = None
    for k, n in enumerate(names):
        share = first if n not in ("seglen", "angle") else axs.get("seglen")
        axs[n] = fig.add_subplot(gs[k], sharex=share)
        if first is None:
            first = axs[n]
    ps.speed_panel(axs["speed"], runs, x)
    if compare:
        ps.difference_panel(axs["diff"], runs[0], runs[1], x)
    ps.axis_panel(axs["accel"], runs, x, "accel")
    ps.axis_panel(axs["jerk"], runs, x, "jerk")
    if servo:
        ps.tracking_panel(axs["track"], runs, x)
    axs["jerk" if not servo else "track"].set_xlabel(ps.X_LABEL[x])
    ps.fig8_panels(axs["seglen"], axs["angle"], runs)
    return len(names)


def _aspect(sim) -> float:
    """Width / height of the XY extent of a run's path."""
    p = sim.path
    if not len(p):
        return 1.0
    pts = np.concatenate([p.p0, p.p1])[:, :2]
    w, h = np.ptp(pts, axis=0)
    return float(w / h) if h > 1e-9 else 10.0


def _layout(n_path_rows: int, n_signal_rows: int, n_cols: int, h_path: float = 3.6):
    from matplotlib.figure import Figure
    h_sig = 1.9
    fig = Figure(figsize=(max(10.0, 3.6 * n_cols), h_path * n_path_rows + h_sig * n_signal_rows),
                 layout="constrained")
    outer = fig.add_gridspec(2, 1, height_ratios=[h_path * n_path_rows, h_sig * n_signal_rows])
    return fig, outer


def _suptitle(fig, text: str, fontsize: float = 12.0):
    """The figure title, wrapped to the figure's width (long file names ran off the right
    edge): about 0.55 em per character of DejaVu Sans."""
    import textwrap

    width = max(20, int(fig.get_figwidth() * 72.0 / (0.55 * fontsize)))
    return fig.suptitle(textwrap.fill(text, width, break_long_words=True), fontsize=fontsize)


def _check_x(x: str) -> str:
    if x not in X_MODES:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"--x {x}: use time or length", file="<--x>")
    return x


def plot_analysis(sim, traj, out, *, title: str = "", file: str | None = None,
                  x: str = "length") -> Path:
    """Backplot (views coloured by speed) over the signal and Fig. 8 panels of one run."""
    from .plot_data import as_predicted
    check_output(out)
    _check_x(x)
    traj = as_predicted(traj, sim.total_time_s)
    if str(out).lower().endswith(".html"):
        from .plot_html import html_analysis
        return html_analysis(sim, traj, out, title=title or _name(file), x=x)
    from .plot_path import draw_path
    views = _views([sim])
    runs = [(sim, traj, _name(file) or "program")]
    n_sig = 7 if traj.tracking_error_mm is not None else 6
    fig, outer = _layout(1, n_sig, len(views))
    top = outer[0].subgridspec(1, len(views))
    norm = _speed_norm([sim])
    for k, v in enumerate(views):
        ax = fig.add_subplot(top[k])
        lc = draw_path(ax, sim, traj, v, norm)
        ax.set_title(f"{v}: colour = predicted speed", fontsize=9)
    fig.colorbar(lc, ax=fig.axes[len(views) - 1], label="path speed (mm/s)", shrink=0.8)
    rows = outer[1].subgridspec(n_sig, 1)
    _signal_rows(fig, rows, runs, x, compare=False)
    _suptitle(fig, title or f"repost analyze: {_name(file)} on {sim.profile.name}")
    return save(fig, out)


def plot_compare(sims, trajs, labels, out, *, title: str = "", files=(None, None),
                 x: str = "length") -> Path:
    """A and B side by side (backplots coloured by speed), where B saves time, signals with B - A."""
    from .plot_data import as_predicted
    check_output(out)
    _check_x(x)
    trajs = [as_predicted(t, s.total_time_s) for s, t in zip(sims, trajs)]
    if str(out).lower().endswith(".html"):
        from .plot_html import html_compare
        return html_compare(sims, trajs, labels, out, title=title, x=x,
                            names=[_name(f) for f in files])
    from .plot_path import draw_path, draw_saved
    views = _views(sims)
    names = [f"{lab} = {_name(f)}" if f else lab for lab, f in zip(labels, files)]
    runs = [(s, t, lab) for s, t, lab in zip(sims, trajs, labels)]
    servo = all(t.tracking_error_mm is not None for t in trajs)
    wide = views == ["XY"] and _aspect(sims[0]) > 1.8     # a wide part: A, B, saved stacked
    n_rows, n_cols = (3, 1) if wide else (len(views), 3)
    row_h = min(3.6, max(1.6, 8.5 / _aspect(sims[0]) + 0.6)) if wide else 3.6
    fig, outer = _layout(n_rows, 8 if servo else 7, n_cols, h_path=row_h)
    grid = outer[0].subgridspec(n_rows, n_cols)
    norm = _speed_norm(sims)
    for r, v in enumerate(views):
        cells = [grid[k, 0] for k in range(3)] if wide else [grid[r, k] for k in range(3)]
        for c in range(2):
            ax = fig.add_subplot(cells[c])
            lc = draw_path(ax, sims[c], trajs[c], v, norm)
            ax.set_title(f"{names[c] if wide else labels[c]} ({v}, predicted "
                         f"{sims[c].total_time_s:.3f} s)", fontsize=9)
            if r == 0 and (wide or c == 1):
                fig.colorbar(lc, ax=ax, label="path speed (mm/s)", shrink=0.9)
        ax = fig.add_subplot(cells[2])
        sc = draw_saved(ax, trajs[0], trajs[1], sims[0], v)
        if r == 0:
            fig.colorbar(sc, ax=ax, label="s saved per stretch\n(green: B faster)", shrink=0.9)
    rows = outer[1].subgridspec(8 if servo else 7, 1)
    _signal_rows(fig, rows, runs, x, compare=True)
    _suptitle(fig, title or f"repost compare: {' vs '.join(names)} on {sims[0].profile.name}")
    return save(fig, out)


def plot_measured(caps, out, *, magnify: float | None = None, title: str = "") -> Path:
    """Fig. 10 (trajectory with magnified error) and Fig. 11 (feedback spectrum) and
    set-point speed / tracking error over time, one column per capture."""
    from .capture import spectrum
    fig, axs = _figure(4, len(caps), height=2.6)
    for c, cap in enumerate(caps):
        col = axs[:, c]
        sp, fb, t = cap.setpoint_mm, cap.feedback_mm, cap.time_s
        e = sp - fb
        k = min(2, sp.shape[1])
        emax = float(np.max(np.abs(e[:, :k]))) if e.size else 0.0
        span = float(np.ptp(sp[:, :k])) if sp.size else 1.0
        mag = magnify or max(1.0, round(0.05 * span / emax) if emax > 0 else 1.0)
        tt, s1, f1, e1 = _thin(t, sp, fb, e)
        if k == 2:
            col[0].plot(s1[:, 0], s1[:, 1], lw=0.8, label="set-point")
            col[0].plot(s1[:, 0] - mag * e1[:, 0], s1[:, 1] - mag * e1[:, 1], lw=0.6,
                        label=f"feedback, error x{mag:g}")
            col[0].set_aspect("equal", adjustable="datalim")
        else:
            col[0].plot(tt, s1[:, 0], lw=0.8, label="set-point")
            col[0].plot(tt, s1[:, 0] - mag * e1[:, 0], lw=0.6, label=f"error x{mag:g}")
        col[0].legend(fontsize=6)
        col[0].set_title(Path(cap.file).name, fontsize=8)
        dt = float(np.median(np.diff(t)))
        vel = np.gradient(sp, t, axis=0)
        col[1].plot(tt, _thin(np.linalg.norm(vel[:, :min(3, vel.shape[1])], axis=1))[0], lw=0.8)
        col[1].set_ylabel("set-point speed (mm/s)")
        col[2].plot(tt, np.linalg.norm(e1[:, :min(3, e1.shape[1])], axis=1) * 1000.0, lw=0.8)
        col[2].set_ylabel("tracking error (µm)")
        col[2].set_xlabel("time (s)")
        for i, ax in enumerate(cap.axes[:3]):
            f, amp = spectrum(fb[:, i], dt)
            f, amp = _thin(f, amp)
            col[3].semilogy(f[1:], np.maximum(amp[1:], 1e-12), lw=0.6, label=ax)
        col[3].set_xlabel("frequency (Hz)")
        col[3].set_ylabel("feedback amplitude (mm)")
        col[3].legend(fontsize=6)
    _suptitle(fig, title or "repost measured")
    return save(fig, out)
