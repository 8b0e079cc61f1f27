"""Check a ``report.html`` in headless Chromium: it renders, every embedded image decodes and is
laid out, and the page logs no console errors. Needs Debian's ``chromium`` (not a dependency).

Run:  python scripts/check_report.py results/report.html [--screenshot report.png]
"""

from __future__ import annotations

import argparse
import base64
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]

# count the laid-out images whose natural size is non-zero, and report it in the DOM
PROBE = """<script>window.addEventListener('load', () => {
  const imgs = [...document.images];
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 0 && i.width > 0).length;
  document.body.setAttribute('data-images', ok + '/' + imgs.length);
});</script>"""


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("report", type=Path)
    parser.add_argument("--screenshot", type=Path, default=None)
    args = parser.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("chromium not found: apt-get install chromium", file=sys.stderr)
        return 2
    html = args.report.read_text()
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', html)
    bad = [i for i, b in enumerate(images) if base64.b64decode(b)[:8] != b"\x89PNG\r\n\x1a\n"]
    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "probe.html"
        probe.write_text(html.replace("</body>", PROBE + "</body>"))
        profile = ["--user-data-dir=" + str(Path(tmp) / "profile")]
        dom = subprocess.run([chromium, *FLAGS, *profile, "--enable-logging=stderr", "--v=0",
                              "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120)
        if args.screenshot:
            subprocess.run([chromium, *FLAGS, *profile, "--window-size=1200,3000",
                            f"--screenshot={args.screenshot.resolve()}", args.report.resolve().as_uri()],
                           capture_output=True, text=True, timeout=120)
    loaded = re.search(r'data-images="(\d+)/(\d+)"', dom.stdout)
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    print(f"{args.report}: {len(images)} embedded PNGs, {len(bad)} undecodable; "
          f"laid out: {loaded.group(0) if loaded else 'unknown'}; console messages: {len(console)}")
    for line in console:
        print("  " + line)
    ok = dom.returncode == 0 and not bad and loaded and loaded.group(1) == loaded.group(2) and not console
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
