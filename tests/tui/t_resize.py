"""Resize during a run (tmux resize-window 80x24 -> 200x50 -> 100x30 -> 80x24): the screen
is redrawn whole each time (header first, legend last, no line wider than the window, no
stale text), and the run goes on (simulated time keeps increasing).  The title bar is the
version, the plant's absolute path and the run state at the right edge, whatever the length
of the path (the checkout's folder): a path too long loses its beginning, "..." in its place."""
import os
import re
import time

import tuitest as tt

tt.pack_laws()
t = tt.Tui(tt.run_args("--out", "rs.h5", "--excite", "sine:FLAP:1:5"), name="rs")
t.wait(r"^SYS2 ")
t.keys("r")
t.wait(r"^Run running +t +0\.[3-9]")
last = t.sim_time()
for cols, rows in ((200, 50), (100, 30), (80, 24), (60, 20), (120, 40)):
    tt.tmux("resize-window", "-t", "rs", "-x", str(cols), "-y", str(rows))
    # wait until the layout matches the new size: the legend on the last row
    end = time.time() + 5
    while True:
        s = t.screen()
        lines = s.rstrip("\n").split("\n")
        if (len(lines) == rows and lines[-1].startswith("?Help") and
                len(lines[0].rstrip()) > cols - 3) or time.time() > end:
            break
        time.sleep(0.05)
    assert len(lines) == rows, f"{cols}x{rows}: {len(lines)} lines"
    assert all(len(l) <= cols for l in lines), f"{cols}x{rows}: a line too wide"
    assert lines[0].rstrip().endswith("[running]") and len(lines[0].rstrip()) > cols - 3, \
        f"header not redrawn to the new width: {lines[0]!r}"
    m = re.match(r"^ sarec \S+  (\S+) +\[running\]$", lines[0].rstrip())
    assert m, f"title bar: {lines[0]!r}"
    real = os.path.realpath(tt.PLANT)
    shown = m.group(1)
    assert shown == real or (shown.startswith("...") and real.endswith(shown[3:])), \
        f"title bar path {shown!r} is not {real!r} or its end"
    assert s.count("Plant typsec") == 1 and s.count("?Help") == 1, "stale copies on screen"
    now = t.sim_time()
    assert now > last, f"run stalled at {now} after resize to {cols}x{rows}"
    last = now
    print(f"{cols}x{rows} ok at t={now}")
t.keys("x")
t.wait(r"^Run stopped")
f = tt.h5_wait("rs.h5")
assert tt.attr(f, "status") == "stopped"
t.keys("q")
t.kill()
print("ok")
