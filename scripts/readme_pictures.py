"""The README's pictures from a results folder of ``brakefe run``: the top of its report as
headless Chromium shows it (``report_top.png``) and the headline's squeal mode (``squeal_mode.png``).

Run:  python scripts/readme_pictures.py results --out docs
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from check_report import check  # noqa: E402  (a script beside this one)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("results", type=Path)
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--height", type=int, default=1150, help="pixels of the report's top kept")
    args = parser.parse_args()
    summary = json.loads((args.results / "summary.json").read_text())
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "report.png"
        result = check(args.results / "report.html", args.results / "summary.json", shot)
        if not result.ok:
            print("report check failed:", *result.problems, sep="\n  ")
            return 1
        with Image.open(shot) as im:
            im.crop((0, 0, im.width, min(args.height, im.height))).save(args.out / "report_top.png", optimize=True)
    top = summary["headline"]
    drawn = [s for s in summary["squeal_modes"] if s.get("png") and top and s["modes"] == top["modes"]]
    if drawn:
        with Image.open(args.results / drawn[0]["png"]) as im:
            im.save(args.out / "squeal_mode.png", optimize=True)
    print(f"wrote {args.out / 'report_top.png'}" + (f", {args.out / 'squeal_mode.png'}" if drawn else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
