"""Writes one benchmark's section of docs/PERFORMANCE.md, with the command and the machine."""
from __future__ import annotations

import datetime
import os
import pathlib
import platform
import re
import shlex
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "PERFORMANCE.md"
HEADER = """# Performance

Every section below is written by a benchmark in `bench/`, with the command that produced it
and the machine it ran on. Compare ratios within one run: absolute timings on a shared machine
drift.
"""


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def invocation() -> list[str]:
    """How to run this script again from the repository's root."""
    script = pathlib.Path(sys.argv[0])
    if script.suffix != ".py":  # e.g. blender, whose arguments name the script
        return [script.as_posix()]
    try:
        script = script.resolve().relative_to(ROOT)
    except ValueError:
        pass
    return [sys.executable, script.as_posix()]


def update_section(name: str, body: str) -> None:
    """Replaces (or appends) the section `name` of docs/PERFORMANCE.md."""
    command = " ".join(shlex.quote(a) for a in [*invocation(), *sys.argv[1:]])
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    block = (f"<!-- bench:{name}:begin -->\n{body.rstrip()}\n\n"
             f"Command: `{command}`  \nMachine: {machine()}  \nRun: {stamp}\n"
             f"<!-- bench:{name}:end -->")
    text = DOC.read_text() if DOC.exists() else HEADER
    pattern = re.compile(rf"<!-- bench:{re.escape(name)}:begin -->.*?<!-- bench:{re.escape(name)}:end -->",
                         re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    DOC.write_text(text)
