"""``brakefe cache``: list, size or clear the cache."""

from __future__ import annotations

import argparse
import time


def main(args: argparse.Namespace) -> int:
    from brakefe.fe.store import cache_dir, cache_entries, clear_cache, software

    folder = cache_dir()
    if args.action == "clear":
        count, freed = clear_cache(stale_only=args.stale)
        print(f"removed {count} {'stale ' if args.stale else ''}entr{'y' if count == 1 else 'ies'} "
              f"({freed / 1e6:.1f} MB) from {folder}")
        return 0
    entries = cache_entries()
    total = sum(e.size for e in entries)
    stale = [e for e in entries if not e.current]
    if args.action == "list":
        now = software()
        print(f"{folder}: brakefe {now['brakefe']} (code {now['code_sha256'][:12]}), "
              + ", ".join(f"{k} {v}" for k, v in now.items() if k not in ("brakefe", "code_sha256")))
        for e in entries:
            made = e.software
            by = (f"brakefe {made.get('brakefe', '?')} (code {made.get('code_sha256', '?')[:12]})"
                  if made else "unknown software")
            print(f"  {e.path.name[:28]:<28} {e.kind:<9} {e.size / 1e6:9.1f} MB  "
                  f"{time.strftime('%Y-%m-%d %H:%M', time.localtime(e.mtime))}  "
                  f"{'current' if e.current else 'STALE, made by ' + by}")
    print(f"{len(entries)} entr{'y' if len(entries) == 1 else 'ies'}, {total / 1e6:.1f} MB"
          + (f"; {len(stale)} stale ({sum(e.size for e in stale) / 1e6:.1f} MB): "
             "'brakefe cache clear --stale' removes them" if stale else ""))
    return 0


def add_parser(sub) -> None:
    """Add the command to the subparsers ``sub``."""
    cache = sub.add_parser("cache", help="list, size or clear the cache of component modes and "
                                         "whole-brake models ($BRAKEFE_CACHE_DIR, ~/.cache/brakefe)")
    cache.add_argument("action", choices=("list", "size", "clear"))
    cache.add_argument("--stale", action="store_true",
                       help="clear: only the entries made by other software (never used again)")
    cache.set_defaults(run=main)
