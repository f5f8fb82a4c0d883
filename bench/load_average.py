"""The machine's load average, which every benchmark prints before and after
its run. Flying Edges uses every core, so a loaded machine slows it more
than vkiso and flatters the ratios: a run taken above a load of 1.5 is
flagged, and the README's tables come from runs that are not."""

import os

LOADED_ABOVE = 1.5


def now():
    """The one-minute load average, or None where it cannot be read."""
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def report(before, after):
    """A dict for the JSON and a line for the table."""
    loaded = any(v is not None and v > LOADED_ABOVE for v in (before, after))
    fmt = lambda v: "?" if v is None else f"{v:.2f}"
    line = f"load average before {fmt(before)}, after {fmt(after)}"
    if loaded:
        line += f" (above {LOADED_ABOVE}: a loaded machine; the ratios to multi-threaded peers are flattered)"
    return {"before": before, "after": after, "loaded": loaded, "threshold": LOADED_ABOVE}, line
