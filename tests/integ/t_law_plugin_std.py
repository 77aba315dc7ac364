"""`sarec law show` on a control-law plugin without --standard: the plugin of
tests/plugins/tp_law.c names no standard, and its channels (NIBAFTZ, HTCMD) fit only the
installed S4T standard, which is used and said to be inferred; --standard still overrides
(and a standard its channels do not fit is refused).  Variants of tp_law.c built with -D: a
plugin that names its standard gets it, without a note; channels that fit no installed
standard, or (with a data folder holding a second copy of S4T) several, are refused with
one line naming the plugin and the field, exit 1."""
import csv
import io
import os
import re
import shutil
import subprocess

import sarectest as st

TOP = os.environ["SAREC_TOP"]
DATA = os.path.join(os.environ["SAREC_BUILD"], "share/sarec")


def build(src, out, *defines):
    subprocess.run(["cc", "-std=c11", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter",
                    "-shared", "-fPIC", "-fvisibility=hidden", "-I" + os.path.join(TOP, "plugins"),
                    *defines, "-o", out, src], check=True)


def refused(path, pattern, env=None):
    p = st.run("law", "show", path, check=False, env=env)
    print(p.stderr.strip())
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
    assert p.stdout == "" and p.stderr.count("\n") == 1, p.stderr
    assert p.stderr.startswith(f"sarec law show: {path}: field 'standard': "), p.stderr
    assert re.search(pattern, p.stderr), p.stderr


# ---- tests/plugins/tp_law.c: names no standard, S4T channels
build(os.path.join(TOP, "tests/plugins/tp_law.c"), "tp_law.so")
out = st.run("law", "show", "tp_law.so").stdout
print(out)
std_line = re.search(r"^standard +(.*)$", out, re.M).group(1)
assert re.fullmatch(r"S4T \(/.*/standards/s4t\.std\) -- inferred from its channels "
                    r"\(the law names none\)", std_line), std_line
assert re.search(r"^sensor +NIBAFTZ +ACCEL +g +up +12 ", out, re.M), out
assert re.search(r"^control +HTCMD +CMD +deg +ted +2 ", out, re.M), out
csvout = st.run("law", "show", "tp_law.so", "--csv", "--rate", "500").stdout
meta = dict(row for row in csv.reader(io.StringIO(csvout.split("\n\n")[0])))
assert meta["standard"] == "S4T" and meta["rate_hz"] == "500", meta

given = st.run("law", "show", "tp_law.so", "--standard", "S4T").stdout
assert "-- from --standard (the law names none)" in given, given
strip = lambda s: re.sub(r"(?m)^standard .*$", "", s)
assert strip(given) == strip(out)
p = st.run("law", "show", "tp_law.so", "--standard", "typsec", check=False)
print(p.stderr.strip())
assert p.returncode == 1 and "NIBAFTZ" in p.stderr and p.stderr.count("\n") == 1, p.stderr

# ---- variants of tests/plugins/tp_law.c: its standard (or none) and its channels from -D


def gen(out, std, sens, ctl):
    build(os.path.join(TOP, "tests/plugins/tp_law.c"), out, f"-DTP_LAW_STD={std}",
          f'-DTP_LAW_SENS="{sens}"', f'-DTP_LAW_CTL="{ctl}"',
          '-DTP_LAW_NAME="TestFSS_B_m050q040_v1"', '-DTP_LAW_PLUGIN="gen_law"')


gen("ts_none.so", "NULL", "TSTEZ", "FLAPCMD")
out = st.run("law", "show", "ts_none.so").stdout
assert re.search(r"^standard +typsec \(.*/typsec\.std\) -- inferred from its channels", out,
                 re.M), out
assert re.search(r"^sensor +TSTEZ ", out, re.M), out

gen("ts_named.so", '"typsec"', "TSTEZ", "FLAPCMD")
out = st.run("law", "show", "ts_named.so").stdout
assert re.search(r"^standard +typsec \(.*/typsec\.std\)$", out, re.M), out

gen("ts_empty.so", '""', "TSTEZ", "FLAPCMD")  # "" is none, as for a .law's NULL
out = st.run("law", "show", "ts_empty.so").stdout
assert re.search(r"^standard +typsec \(.*\) -- inferred", out, re.M), out

gen("mixed.so", "NULL", "TSTEZ", "HTCMD")  # a typsec sensor, an S4T command
refused("mixed.so", r"the law names no channel standard, and no standard in "
        r"\S+/standards has all its channels$")
p = st.run("law", "show", "mixed.so", "--standard", "S4T", check=False)
assert p.returncode == 1 and "TSTEZ" in p.stderr, p.stderr

# two installed standards with the same channels: not a guess
os.makedirs("data/standards")
shutil.copy(os.path.join(DATA, "standards/s4t.std"), "data/standards/s4t.std")
with open(os.path.join(DATA, "standards/s4t.std")) as f, \
        open("data/standards/s4tcopy.std", "w") as g:
    g.write(re.sub(r"(?m)^standard S4T$", "standard S4TCOPY", f.read()))
env = dict(os.environ, SAREC_DATADIR=os.path.abspath("data"))
refused("tp_law.so", r"its channels fit several in \S+/data/standards \(S4T, S4TCOPY\)$",
        env=env)
out = st.run("law", "show", "tp_law.so", "--standard", "s4tcopy", env=env).stdout
assert re.search(r"^standard +S4TCOPY \(.*/data/standards/s4tcopy\.std\) -- from --standard",
                 out, re.M), out

# .law files name their standard: unchanged
law = sorted(os.listdir(os.path.join(DATA, "laws")))
law = [x for x in law if x.endswith(".law")][0]
out = st.run("law", "show", os.path.join(DATA, "laws", law)).stdout
assert re.search(r"^standard +S4T \(.*/s4t\.std\)$", out, re.M), out
print("ok")
