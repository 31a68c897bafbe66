"""``--report FILE.json|FILE.html``: the batch summary as data or as a page.

JSON schema ``repost.batch-report/1`` (stable; documented in docs/batch.md):
top-level ``schema``, ``repost_version``, ``created_utc``, ``elapsed_s``,
``interrupted``, ``exit_code``, ``settings_fingerprint``, ``settings``,
``totals``, ``problems`` (discovery messages) and ``files`` (one object per
file, :meth:`FileOutcome.as_dict`).

``problems`` also holds, per file, the warnings a single post prints
(``{"severity": "warning", "code": null, "file": rel, "message": ..., "text":
"rel: warning: ..."}``), and each file object its ``warnings``.

The HTML report is a summary page plus one page per program in the folder
``<report name>.files/`` beside it, linked from the summary table: the file's
figures, its warnings and error, and (where the post changed something, see
:mod:`.plots`) its before/after backplot and signal plots as PNG data URIs.
Pages are rendered by jinja2 with autoescape on: file names, error messages,
the offending source line -- everything that comes from programs or paths --
is escaped; no script is used.
"""

from __future__ import annotations

import base64
import dataclasses
import datetime as _dt
import json
import os
import re
from typing import Any, Iterable, Mapping

from .. import __version__
from .outcome import FileOutcome
from .summary import COLUMNS, totals
from ..errors import Code

SCHEMA = "repost.batch-report/1"


def _jsonable(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return str(obj)


def report_data(outcomes: Iterable[FileOutcome], *, settings: Any = None,
                fingerprint: str | None = None, problems: Iterable[Any] = (),
                elapsed_s: float = 0.0, interrupted: bool = False, exit_code: int = 0
                ) -> dict[str, Any]:
    outs = list(outcomes)
    return {
        "schema": SCHEMA,
        "repost_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "elapsed_s": round(elapsed_s, 3),
        "interrupted": interrupted,
        "exit_code": exit_code,
        "settings_fingerprint": fingerprint,
        "settings": _jsonable(settings),
        "totals": totals(outs),
        "problems": [{"severity": p.severity, **_err(p.error)} for p in problems]
        + [_warning(o.rel, w) for o in outs for w in o.warnings],
        "files": [o.as_dict() for o in outs],
    }


def _warning(rel: str, message: str) -> dict[str, Any]:
    return {"severity": "warning", "code": None, "message": message, "file": rel, "line": None,
            "col": None, "source_line": None, "hint": None, "text": f"{rel}: warning: {message}"}


def _err(e) -> dict[str, Any]:
    from .outcome import error_dict
    return error_dict(e)


def png_data_uri(png: bytes) -> str:
    """``data:image/png;base64,...`` for an ``<img src>`` (checked PNG header)."""
    if not png.startswith(b"\x89PNG\r\n\x1a\n"):
        raise ValueError("not a PNG image")
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


_CSS = """body{font-family:system-ui,sans-serif;margin:2em;color:#222}
table{border-collapse:collapse;font-size:90%}th,td{padding:3px 8px;border-bottom:1px solid #ddd}
td.n{text-align:right;font-variant-numeric:tabular-nums}tr.failed{background:#fde8e8}
tr.skipped{color:#777}pre{background:#f6f6f6;padding:.6em;overflow-x:auto}
img{max-width:100%;border:1px solid #ddd}"""

_SUMMARY = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>repost batch report</title>
<style>{{ css }}</style></head><body>
<h1>repost batch report</h1>
<p>{{ t.files }} files: {{ t.ok }} ok, {{ t.skipped }} skipped, {{ t.failed }} failed,
{{ t.interrupted }} interrupted; elapsed {{ d.elapsed_s }} s; repost {{ d.repost_version }};
{{ d.created_utc }}</p>
{% if t.saving_fraction is not none %}<p>Predicted machining time {{ fmt(t.time_before_s, '.1f') }} s
&rarr; {{ fmt(t.time_after_s, '.1f') }} s (saving {{ fmt(t.saving_fraction * 100, '.1f') }} %).</p>{% endif %}
<table><thead><tr>{% for c in columns %}<th>{{ c }}</th>{% endfor %}</tr></thead><tbody>
{% for f in files %}<tr class="{{ f.status }}"><td>{% if f.page %}<a href="{{ f.page }}">{{ f.rel }}</a>{% else %}{{ f.rel }}{% endif %}</td>
{% for c in f.cells %}<td class="n">{{ c }}</td>{% endfor %}<td>{{ f.status_text }}</td></tr>
{% endfor %}</tbody></table>
{% if problems %}<h2>Errors and warnings</h2>
{% for p in problems %}<h3>{{ p.rel }}</h3><pre>{{ p.text }}</pre>
{% endfor %}{% endif %}
{% if plotted %}<p>Plots (backplot and signals, before vs after) on the pages of: {% for rel, page in plotted %}<a href="{{ page }}">{{ rel }}</a>{% if not loop.last %}, {% endif %}{% endfor %}.</p>{% endif %}
</body></html>
"""

_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>repost: {{ f.rel }}</title>
<style>{{ css }}</style></head><body>
<p><a href="{{ back }}">&larr; batch report</a></p>
<h1>{{ f.rel }}</h1>
<table>{% for k, v in figures %}<tr><th>{{ k }}</th><td class="n">{{ v }}</td></tr>{% endfor %}</table>
{% if f.get("warnings") %}<h2>Warnings</h2><pre>{% for w in f.get("warnings") %}warning: {{ w }}
{% endfor %}</pre>{% endif %}
{% if f.get("error") %}<h2>Error</h2><pre>{{ f.error.text }}</pre>{% endif %}
{% for title, uri in plots %}<figure><img alt="{{ title }}" src="{{ uri }}"><figcaption>{{ title }}</figcaption></figure>
{% else %}<p>{{ no_plot }}</p>{% endfor %}
</body></html>
"""


def _env():
    import jinja2
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    env.globals.update(fmt=_fmt, css=_CSS)
    return env


def page_name(index: int, rel: str) -> str:
    """The per-program page's file name: index plus a sanitised ``rel`` (no path parts)."""
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", rel)[-80:].lstrip(".") or "program"
    return f"{index:04d}-{safe}.html"


def _cells(f: Mapping[str, Any]) -> list[str]:
    sv = f.get("saving_fraction")
    return [_fmt(f.get("lines_in"), ","), _fmt(f.get("lines_out"), ","),
            _fmt(f.get("runs_refit"), ","), _fmt(f.get("points_in"), ","),
            _fmt(f.get("points_out"), ","), _fmt(f.get("max_deviation_mm"), ".4f"),
            _fmt(f.get("time_before_s"), ".2f"), _fmt(f.get("time_after_s"), ".2f"),
            "-" if sv is None else f"{sv * 100:.1f}%"]


def render_html(data: Mapping[str, Any], plots: Mapping[str, list[tuple[str, bytes]]] | None = None,
                pages_dir: str | None = None) -> str:
    """The summary page; ``pages_dir`` (relative to it) links each file to its page."""
    files = []
    for i, f in enumerate(data["files"]):
        status = f["status"] + (f" {f['error']['code']}" if f.get("error") else "")
        page = f"{pages_dir}/{page_name(i, f['rel'])}" if pages_dir else None
        files.append({"rel": f["rel"], "status": f["status"], "status_text": status,
                      "cells": _cells(f), "page": page})
    problems = [{"rel": f["rel"], "text": f["error"]["text"]} for f in data["files"] if f.get("error")]
    problems += [{"rel": p["file"], "text": p["text"]} for p in data.get("problems", [])]
    plotted = [(f["rel"], f["page"] or "") for f in files if plots and f["rel"] in plots]
    return _env().from_string(_SUMMARY).render(d=data, t=data["totals"], columns=COLUMNS,
                                               files=files, problems=problems, plotted=plotted)


def render_page(f: Mapping[str, Any], plots: list[tuple[str, bytes]], back: str,
                plotting: bool = True) -> str:
    """One program's page: figures, warnings, error, before/after plots."""
    figures = list(zip(COLUMNS[1:-1], _cells(f))) + [("status", f["status"])]
    if not plotting:
        no_plot = 'no plots: matplotlib is not installed (pip install "repost[plot]")'
    elif f["status"] != "ok":
        no_plot = "no plots: the program was not posted"
    else:
        no_plot = "no plots: the post changed neither the points nor the predicted time"
    return _env().from_string(_PAGE).render(
        f=f, figures=figures, back=back, no_plot=no_plot,
        plots=[(title, png_data_uri(png)) for title, png in plots])


def write_report(path: str, data: Mapping[str, Any],
                 plots: Mapping[str, list[tuple[str, bytes]]] | None = None) -> None:
    """Write ``data`` as JSON or HTML (by extension), atomically; temporaries a killed
    run left in the report's folders are removed first (``clean_stale_temps``)."""
    from ..emit.output import clean_stale_temps
    from ..errors import ReposError

    ext = os.path.splitext(path)[1].lower()
    folder = os.path.dirname(path) or "."
    clean_stale_temps([folder, os.path.join(folder, os.path.basename(path) + ".files")])
    if ext == ".json":
        text = json.dumps(data, indent=2, sort_keys=False, allow_nan=False) + "\n"
    elif ext in (".html", ".htm"):
        pages = os.path.basename(path) + ".files"
        text = render_html(data, plots, pages_dir=pages)
        _write_pages(os.path.join(os.path.dirname(path), pages), data, plots or {},
                     back="../" + os.path.basename(path))
    else:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"--report {path}: use a .json or .html file name", file=path)
    _atomic_write(path, text)


def _write_pages(folder: str, data: Mapping[str, Any], plots, back: str) -> None:
    from .plots import plotting_available

    from ..errors import ReposError

    have = plotting_available()
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise ReposError(Code.OUTPUT_NOT_WRITTEN, f"report pages could not be written: {exc.strerror or exc}",
                         file=folder) from None
    for i, f in enumerate(data["files"]):
        _atomic_write(os.path.join(folder, page_name(i, f["rel"])),
                      render_page(f, plots.get(f["rel"], []), back, have))


def _atomic_write(path: str, text: str) -> None:
    """``text`` to ``path`` through a temporary of ``postproc.emit.output``'s pattern
    (``.NAME.repost-tmp-PID-TAIL``) in the same folder, then ``os.replace``: a run
    killed while writing leaves a temporary the next run's ``clean_stale_temps``
    removes (:func:`write_report` cleans its folders first), and a catchable signal
    removes it at once."""
    import tempfile

    from ..emit.output import forget_temp, register_temp, temp_prefix
    from ..errors import ReposError

    folder, name = os.path.split(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=temp_prefix(name), suffix=".tmp", dir=folder or ".")
        register_temp(tmp)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
        forget_temp(tmp)
    except OSError as exc:
        if tmp is not None:
            forget_temp(tmp)
            try:
                os.unlink(tmp)
            except OSError:
                pass
        raise ReposError(Code.OUTPUT_NOT_WRITTEN, f"report could not be written: {exc.strerror or exc}",
                         file=path) from None
