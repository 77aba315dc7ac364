"""`sarec tui --pace 0` is accepted as `sarec run --pace 0` is: as fast as possible (the
status line says "pace max", a 30 s run completes in well under 30 s of wall time, and the
record says pace 0); + and - step from there, and the `:` line takes --pace 0 too.  A
negative pace is refused before the screen starts (exit 2), as by `sarec run`."""
import re
import subprocess
import time

import tuitest as tt

# ---- parsing, without a terminal: the same parser and message as `sarec run`
p = subprocess.run([tt.SAREC, "tui", "--pace", "0", "--help"], capture_output=True, text=True)
assert p.returncode == 0 and "0 as fast as possible" in p.stdout, (p.returncode, p.stdout)
for v in ("-1", "nan", "fast"):
    p = subprocess.run([tt.SAREC, *tt.run_args("--pace", v)], capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    r = subprocess.run([tt.SAREC, "run", "--plant", tt.PLANT, "--point", "0,0", "--pace", v],
                       capture_output=True, text=True)
    print(p.stderr.strip(), "|", r.stderr.strip())
    assert p.returncode == 2 and p.stderr == f"sarec tui: invalid value '{v}' for --pace\n", \
        p.stderr
    assert r.returncode == 2 and r.stderr == f"sarec run: invalid value '{v}' for --pace\n", \
        r.stderr

r = subprocess.run([tt.SAREC, "run", "--plant", tt.PLANT, "--point", "0,0", "--duration", "5",
                    "--pace", "0", "--out", "run.h5", "--quiet"], capture_output=True, text=True)
assert r.returncode == 0, r.stderr

# ---- in tmux
tt.pack_laws()
t = tt.Tui(tt.run_args("--pace", "0", "--duration", "30", "--out", "fast.h5"), name="pace")
_, s = t.wait(r"^Run idle .* pace max ")
print(s)
start = time.time()
t.keys("r")
t.wait(r"^Run completed +t +30\.00 / 30\.00 s .* pace max ", timeout=25)
wall = time.time() - start
print(f"30 s at pace 0 in {wall:.2f} s of wall time")
assert wall < 20, wall
f = tt.h5_wait("fast.h5")
assert tt.attr(f, "status") == "completed", tt.attr(f, "status")
pace = float(f["config"].attrs["pace"])
print("record pace:", pace)
assert pace == 0, pace
f.close()

t.keys("-")
t.wait(r"^Run \w+ .* pace 10x ")
for text, shown in (("--pace 2", "2x"), ("--pace 0", "max")):
    t.keys(":")
    t.wait(r"^:$")
    t.type(text)
    t.keys("Enter")
    t.wait(rf"\A(?!(?s:.*)^:-)(?s:.*)^Run \w+ .* pace {re.escape(shown)} ")
print("ok")
t.keys("q")
t.kill()
