"""Check a ``report.html`` in headless Chromium as a person would read it: it renders, every
embedded picture and animation decodes and is laid out with a size, the page logs nothing to
the console, and (given its ``summary.json``) the verdict shows the numbers of the summary and
the 3-D viewer beside it draws (or says the browser has no WebGL 2) with a clean console.
Needs Debian's ``chromium`` (not a dependency of brakefe; the test suite installs it where it can).

Run:  python scripts/check_report.py results/report.html [--summary results/summary.json]
                                     [--screenshot report.png]
"""

from __future__ import annotations

import argparse
import base64
import html as html_lib
import json
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "gif": b"GIF89a"}
#: WebGL on a machine without a GPU: Chromium's software GL, asked for explicitly.
SOFTWARE_GL = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
#: Chromium's own notes about its software GL driver (the compositor reading the canvas back
#: each frame without a GPU), logged on the page's console channel but not by the page.
DRIVER_NOTE = "GL Driver Message (OpenGL, Performance"

# count the laid-out images whose natural size is non-zero; copy the verdict's text into the DOM
PROBE = """<script>window.addEventListener('load', () => {
  const imgs = [...document.images];
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 0 && i.width > 0).length;
  document.body.setAttribute('data-images', ok + '/' + imgs.length);
  const v = document.getElementById('verdict');
  document.body.setAttribute('data-verdict-height', v ? v.getBoundingClientRect().height : 0);
});</script>"""


@dataclass
class Result:
    """What the check found: ``problems`` is empty when the report is sound."""

    images: int = 0
    laid_out: str = "unknown"
    console: list = field(default_factory=list)
    problems: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def chromium_path() -> str | None:
    """The Chromium executable, or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _verdict_problems(dom: str, summary: dict) -> list[str]:
    """The verdict box must show the summary's headline: its data attributes equal the summary's
    numbers and its visible text the same numbers as printed. ``dom`` is the rendered DOM or the
    page's own source (attributes in either quotes)."""
    box = re.search(r"<section class=[\"']verdict[^\"']*[\"']([^>]*)>(.*?)</section>", dom, re.S)
    if box is None:
        return ["no verdict box (section#verdict) at the top of the page"]
    attrs = dict(re.findall(r"(data-[\w-]+)=[\"']([^\"']*)[\"']", box.group(1)))
    text = html_lib.unescape(re.sub(r"<[^>]+>", " ", box.group(2)))
    top, out = summary.get("headline"), []
    if float(attrs.get("data-propensity", "nan")) != summary["squeal_propensity"]:
        out.append(f"verdict propensity {attrs.get('data-propensity')} != {summary['squeal_propensity']}")
    if top is None:
        if attrs.get("data-mu-cr") != "none" or "No squeal predicted" not in text:
            out.append("summary has no headline but the verdict does not say 'No squeal predicted'")
        return out
    if float(attrs.get("data-mu-cr", "nan")) != top["mu_cr"]:
        out.append(f"verdict mu_cr {attrs.get('data-mu-cr')} != summary {top['mu_cr']}")
    if float(attrs.get("data-frequency-hz", "nan")) != top["frequency_hz"]:
        out.append(f"verdict frequency {attrs.get('data-frequency-hz')} != summary {top['frequency_hz']}")
    a, b = top["modes"]
    pair = f"mode {a}" if a == b else f"modes {a}/{b}"  # a damped mode may grow on its own
    onset = "unstable without friction" if top["mu_cr"] == 0 else f"{top['mu_cr']:.4f}"
    for shown in (onset, f"{top['frequency_hz']:.0f} Hz", pair,
                  f"{summary['squeal_propensity']:.3f}"):
        if shown not in text:
            out.append(f"verdict text does not show {shown!r}")
    return out


def check(report: Path, summary: Path | None = None, screenshot: Path | None = None,
          chromium: str | None = None) -> Result:
    """Render ``report`` in headless Chromium and check it (see the module docstring)."""
    chromium = chromium or chromium_path()
    result = Result()
    if chromium is None:
        result.problems.append("chromium not found: apt-get install chromium")
        return result
    page = report.read_text()
    embedded = re.findall(r'src="data:image/(png|gif);base64,([^"]+)"', page)
    result.images = len(embedded)
    bad = [i for i, (kind, b) in enumerate(embedded) if not base64.b64decode(b).startswith(MAGIC[kind])]
    if bad:
        result.problems.append(f"{len(bad)} embedded pictures do not decode as their type")
    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "probe.html"
        probe.write_text(page.replace("</body>", PROBE + "</body>"))
        profile = ["--user-data-dir=" + str(Path(tmp) / "profile")]
        dom = subprocess.run([chromium, *FLAGS, *profile, "--enable-logging=stderr", "--v=0",
                              "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=180)
        if screenshot is not None:
            subprocess.run([chromium, *FLAGS, *profile, "--window-size=1200,1500",
                            f"--screenshot={screenshot.resolve()}", report.resolve().as_uri()],
                           capture_output=True, text=True, timeout=180)
            if not screenshot.exists():
                result.problems.append("no screenshot written")
    if dom.returncode != 0:
        result.problems.append(f"chromium exited with {dom.returncode}: {dom.stderr[-500:]}")
    loaded = re.search(r'data-images="(\d+)/(\d+)"', dom.stdout)
    result.laid_out = loaded.group(0) if loaded else "unknown"
    if not loaded or loaded.group(1) != loaded.group(2) or int(loaded.group(2)) != result.images:
        result.problems.append(f"pictures laid out: {result.laid_out} of {result.images} embedded")
    height = re.search(r'data-verdict-height="([\d.]+)"', dom.stdout)
    if not height or float(height.group(1)) <= 0:
        result.problems.append("the verdict box is not displayed")
    result.console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    if result.console:
        result.problems.append(f"{len(result.console)} console messages")
    if summary is not None:
        data = json.loads(summary.read_text())
        result.problems += _verdict_problems(dom.stdout, data)
        if data.get("viewer"):
            result.problems += _viewer_problems(report.parent / data["viewer"], chromium)
    return result


def _viewer_problems(viewer: Path, chromium: str) -> list[str]:
    """The 3-D viewer loads with a clean console and draws frames (or says it has no WebGL 2)."""
    if not viewer.exists():
        return [f"{viewer}: missing"]
    with tempfile.TemporaryDirectory() as tmp:
        run = subprocess.run([chromium, *FLAGS, *SOFTWARE_GL, f"--user-data-dir={Path(tmp) / 'profile'}",
                              "--enable-logging=stderr", "--v=0", "--virtual-time-budget=3000",
                              "--dump-dom", viewer.resolve().as_uri()],
                             capture_output=True, text=True, timeout=180)
    webgl = re.search(r'data-webgl="(\w+)"', run.stdout)
    frames = re.search(r'data-frames="(\d+)"', run.stdout)
    console = [line for line in run.stderr.splitlines() if ("CONSOLE" in line or "Uncaught" in line)
               and DRIVER_NOTE not in line]
    out = [f"viewer console: {line}" for line in console]
    if webgl is None:
        out.append("viewer: the page did not start")
    elif webgl.group(1) == "ok" and not (frames and int(frames.group(1)) > 0):
        out.append("viewer: WebGL 2 is there but no frame was drawn")
    return out


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("report", type=Path)
    parser.add_argument("--summary", type=Path, default=None)
    parser.add_argument("--screenshot", type=Path, default=None)
    args = parser.parse_args()
    result = check(args.report, args.summary, args.screenshot)
    print(f"{args.report}: {result.images} embedded pictures; laid out: {result.laid_out}; "
          f"console messages: {len(result.console)}")
    for line in result.console + result.problems:
        print("  " + line)
    print("OK" if result.ok else "FAILED")
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
