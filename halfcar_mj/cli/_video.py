"""Video options shared by ``compare --video`` and ``render``."""

from __future__ import annotations

import argparse


def add_video_args(p: argparse.ArgumentParser) -> None:
    """Add the video size, rate, length, camera and quality options to ``p``."""
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--fps", type=int, default=30)
    p.add_argument("--seconds", type=float, help="length of video (default: whole run)")
    p.add_argument("--camera", choices=["side", "chase"], default="side")
    p.add_argument("--quality", choices=["fast", "high"], default="fast")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
