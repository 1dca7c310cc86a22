"""Open a static HTML page in headless Chromium, fail on console errors, save a full-page screenshot.

    python scripts/screenshot_html.py results/leaderboard.html --out /tmp/leaderboard.png

Needs Debian's ``chromium`` (``apt-get install chromium``). Chromium is started with the flags that
keep it off the network (this machine has none) and with ``--enable-logging=stderr`` so that page
console messages and load errors appear in its log, which this script scans.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--enable-logging=stderr", "--v=0"]
ERROR = re.compile(r"CONSOLE.*(error|Uncaught)|Failed to load resource|net::ERR_FILE_NOT_FOUND", re.I)


def screenshot(page: str, out: str, width: int = 1400, height: int = 6000, timeout: float = 90.0) -> list[str]:
    """Screenshot ``page`` to ``out``; return the console / load errors Chromium logged."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise RuntimeError("chromium not found; install Debian's package: apt-get install chromium")
    url = "file://" + os.path.abspath(page)
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.run([exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}",
                               f"--screenshot={os.path.abspath(out)}", url],
                              capture_output=True, text=True, timeout=timeout)
    if not os.path.exists(out):
        raise RuntimeError(f"chromium wrote no screenshot (exit {proc.returncode}): {proc.stderr[-2000:]}")
    return [line for line in proc.stderr.splitlines() if ERROR.search(line)]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page")
    ap.add_argument("--out", default="leaderboard.png")
    ap.add_argument("--width", type=int, default=1400)
    ap.add_argument("--height", type=int, default=6000)
    a = ap.parse_args(argv)
    errors = screenshot(a.page, a.out, a.width, a.height)
    for line in errors:
        print("console error:", line, file=sys.stderr)
    print(f"wrote {a.out}; {len(errors)} console error(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
