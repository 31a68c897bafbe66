"""Measured captures (``repost measured``): CSV reader, writer and analysis.

The GNC62's own export format is not public, so captures are CSV text:

* optional ``#`` comment lines, then a header row, then one row per sample;
* first column ``time_s`` (seconds, strictly increasing);
* per axis ``<ax>_set_mm`` (commanded / set-point position) and ``<ax>_fb_mm``
  (feedback: linear-encoder position), ``<ax>`` in x, y, z, a, b, c; at least one
  axis, both columns for each axis.

Example: ``time_s,x_set_mm,y_set_mm,z_set_mm,x_fb_mm,y_fb_mm,z_fb_mm``.
Bad files raise RP611 located at the offending line.  Files above
``max_rows`` rows (default 2 M, an hour at 2 ms) are refused (bounded cost).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Code, ReposError

AXIS_NAMES = ("x", "y", "z", "a", "b", "c")
CAPTURE_ERROR = 611


@dataclass(frozen=True)
class Capture:
    file: str
    axes: tuple[str, ...]
    time_s: np.ndarray       # (m,)
    setpoint_mm: np.ndarray  # (m, k)
    feedback_mm: np.ndarray  # (m, k)

    @property
    def error_mm(self) -> np.ndarray:
        return self.setpoint_mm - self.feedback_mm


def _err(msg, file, line=0, src=None, hint=None):
    return ReposError(CAPTURE_ERROR, msg, file=file, line=line, col=1 if line else 0,
                      source_line=src, hint=hint)


def read_capture(path: str | Path, *, max_rows: int = 2_000_000) -> Capture:
    """Read a capture CSV (module docstring)."""
    file = str(path)
    try:
        fh = open(path, newline="", encoding="utf-8")
    except OSError as exc:
        raise ReposError(Code.SETTINGS_UNREADABLE, f"capture cannot be read: {exc.strerror}", file=file) from None
    with fh:
        header, header_line, rows = None, 0, []
        for lineno, raw in enumerate(fh, 1):
            text = raw.strip()
            if not text or text.startswith("#"):
                continue
            cells = next(csv.reader([text]))
            if header is None:
                header, header_line = [c.strip().lower() for c in cells], lineno
                cols = _columns(header, file, lineno, raw)
                continue
            if len(cells) != len(header):
                raise _err(f"row has {len(cells)} values, the header has {len(header)}", file, lineno, raw)
            try:
                vals = [float(c) for c in cells]
            except ValueError:
                raise _err("row holds a value that is not a number", file, lineno, raw) from None
            if not all(math.isfinite(v) for v in vals):
                raise _err("row holds NaN or infinity", file, lineno, raw)
            rows.append(vals)
            if len(rows) > max_rows:
                raise _err(f"capture has more than {max_rows} rows", file, lineno)
    if header is None:
        raise _err("capture is empty (no header row)", file,
                   hint="first row: time_s,x_set_mm,...,x_fb_mm,...")
    if len(rows) < 2:
        raise _err("capture needs at least two samples", file, header_line)
    data = np.array(rows)
    t = data[:, cols["time"]]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise _err("time_s must increase strictly", file, 0,
                   hint=f"sample {bad[0] + 2} is not later than the one before")
    axes = tuple(cols["axes"])
    sp = data[:, [cols["set"][a] for a in axes]]
    fb = data[:, [cols["fb"][a] for a in axes]]
    return Capture(file, axes, t, sp, fb)


def _columns(header, file, lineno, raw):
    if not header or header[0] != "time_s":
        raise _err("first column must be time_s", file, lineno, raw,
                   hint="header: time_s,x_set_mm,y_set_mm,z_set_mm,x_fb_mm,y_fb_mm,z_fb_mm")
    sets, fbs = {}, {}
    for i, name in enumerate(header[1:], 1):
        parts = name.split("_")
        if len(parts) == 3 and parts[0] in AXIS_NAMES and parts[2] == "mm" and parts[1] in ("set", "fb"):
            (sets if parts[1] == "set" else fbs)[parts[0]] = i
        else:
            raise _err(f"unknown column {name!r}", file, lineno, raw,
                       hint="columns are <axis>_set_mm and <axis>_fb_mm (axis x, y, z, a, b, c)")
    axes = [a for a in AXIS_NAMES if a in sets or a in fbs]
    missing = [a for a in axes if a not in sets or a not in fbs]
    if not axes or missing:
        raise _err("each axis needs both <axis>_set_mm and <axis>_fb_mm"
                   + (f" (missing for {', '.join(missing)})" if missing else ""), file, lineno, raw)
    return {"time": 0, "set": sets, "fb": fbs, "axes": axes}


def write_capture(path: str | Path, time_s, setpoint_mm, feedback_mm, axes=("x", "y", "z")) -> None:
    """Write a capture CSV in the documented format."""
    sp = np.asarray(setpoint_mm, float)
    fb = np.asarray(feedback_mm, float)
    header = ["time_s"] + [f"{a}_set_mm" for a in axes] + [f"{a}_fb_mm" for a in axes]
    data = np.column_stack([np.asarray(time_s, float), sp, fb])
    with open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# repost capture: set-point and feedback positions\n")
        fh.write(",".join(header) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.9g")


def _moving_time_s(t: np.ndarray, sp: np.ndarray) -> float:
    """Summed length of the sampling intervals in which the set point moves (chord speed
    above 1e-6 mm/s): n samples are n - 1 intervals, so it never exceeds the total time."""
    dt = np.diff(t)
    step = np.linalg.norm(np.diff(sp, axis=0), axis=1)
    return float(dt[step > 1e-6 * dt].sum())


def analyse(cap: Capture) -> dict:
    """Time, set-point speed / acceleration / jerk and tracking-error figures."""
    t, sp = cap.time_s, cap.setpoint_mm
    dt = float(np.median(np.diff(t)))
    lin = [i for i, a in enumerate(cap.axes) if a in ("x", "y", "z")]
    vel = np.gradient(sp, t, axis=0)
    acc = np.gradient(vel, t, axis=0)
    jerk = np.gradient(acc, t, axis=0)
    speed = np.linalg.norm(vel[:, lin], axis=1) if lin else np.zeros(t.size)
    e = cap.error_mm
    moving = speed > 1e-6
    out = {
        "schema": "repost.measured/1", "file": cap.file, "axes": list(cap.axes),
        "samples": int(t.size), "sample_period_s": round(dt, 9),
        "total_time_s": round(float(t[-1] - t[0]), 6),
        "moving_time_s": round(_moving_time_s(t, sp[:, lin]), 6) if lin else 0.0,
        "path_length_mm": round(float(np.sum(np.linalg.norm(np.diff(sp[:, lin], axis=0), axis=1))), 6)
        if lin else 0.0,
        "peak_speed_mm_s": round(float(speed.max()), 6),
        "mean_speed_mm_s": round(float(speed[moving].mean()), 6) if moving.any() else 0.0,
        "axes_data": {},
        "tracking_error_max_norm_mm": round(float(np.max(np.linalg.norm(e[:, lin], axis=1))), 7)
        if lin else 0.0,
    }
    for i, a in enumerate(cap.axes):
        out["axes_data"][a] = {
            "peak_accel": round(float(np.max(np.abs(acc[:, i]))), 4),
            "rms_accel": round(float(np.sqrt(np.mean(acc[:, i] ** 2))), 4),
            "peak_jerk": round(float(np.max(np.abs(jerk[:, i]))), 2),
            "max_error_mm": round(float(np.max(np.abs(e[:, i]))), 7),
            "rms_error_mm": round(float(np.sqrt(np.mean(e[:, i] ** 2))), 7),
            "dominant_frequency_hz": round(float(_dominant(cap.feedback_mm[:, i], dt)), 4),
        }
    return out


def spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of a detrended, Hann-windowed signal."""
    x = np.asarray(x, float)
    n = x.size
    trend = np.linspace(x[0], x[-1], n)
    w = np.hanning(n)
    amp = np.abs(np.fft.rfft((x - trend) * w)) * 2.0 / max(w.sum(), 1e-300)
    return np.fft.rfftfreq(n, dt), amp


def _dominant(x, dt) -> float:
    f, a = spectrum(x, dt)
    if f.size < 2 or np.max(a[1:]) <= 1e-12 * max(1.0, float(np.max(np.abs(x)))):
        return 0.0      # a still axis has no dominant frequency
    return float(f[1:][np.argmax(a[1:])])


def format_text(m: dict) -> str:
    lines = [f"file            {m['file']}",
             f"samples         {m['samples']} every {m['sample_period_s'] * 1000:g} ms, axes {','.join(m['axes'])}",
             f"machining time  {m['total_time_s']:.3f} s (moving {m['moving_time_s']:.3f} s)",
             f"path length     {m['path_length_mm']:.3f} mm",
             f"set-point speed peak {m['peak_speed_mm_s']:.3f} mm/s, mean {m['mean_speed_mm_s']:.3f} mm/s",
             f"tracking error  max {m['tracking_error_max_norm_mm'] * 1000:.2f} um"]
    for a, d in m["axes_data"].items():
        lines.append(f"  {a}: acc peak {d['peak_accel']:.1f} rms {d['rms_accel']:.1f} mm/s^2, jerk peak "
                     f"{d['peak_jerk']:.0f} mm/s^3, error max {d['max_error_mm'] * 1000:.2f} rms "
                     f"{d['rms_error_mm'] * 1000:.2f} um, feedback peak at {d['dominant_frequency_hz']:.2f} Hz")
    return "\n".join(lines)
