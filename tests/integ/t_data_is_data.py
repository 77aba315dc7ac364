"""Data is data (issue 15, item 3): a file is loaded as a plugin, and its code run, only
when its name ends in .so.  A shared object named x.plant or x.law is refused with one
line by run, info and law show, and its constructor never runs (the test plugin tp_ctor
creates $SAREC_TEST_CTOR_MARK when loaded; loaded as tp_ctor.so it does, which shows the
check can fail)."""
import os
import shutil

import sarectest as st

B = os.environ["SAREC_BUILD"]
SO = os.path.join(B, "tests/plugins/tp_ctor.so")
MARK = os.path.abspath("ctor-ran")
ENV = dict(os.environ, SAREC_TEST_CTOR_MARK=MARK)
shutil.copy(SO, "x.plant")
shutil.copy(SO, "x.law")
shutil.copy(SO, "x")
shutil.copy(SO, "ok.so")

for args, what in ((["info", "x.plant"], "plant set"), (["info", "./x"], "plant set"),
                   (["run", "--plant", "x.plant", "--point", "0,0", "--duration", "0.1",
                     "--out", "r.h5"], "plant set"),
                   (["law", "show", "x.law"], "law"), (["info", "x.law"], "law"),
                   (["run", "--plant", "typsec", "--mach", "0.5", "--q", "40", "--law1", "x.law",
                     "--out", "r.h5"], "law")):
    p = st.run(*args, check=False, env=ENV)
    err = p.stderr.strip()
    print(f"exit {p.returncode}: {err}")
    assert p.returncode == 1 and len(err.splitlines()) == 1, (p.returncode, err)
    assert f"a shared object, not a {what} file: not loaded" in err, err
    assert not os.path.exists(MARK), f"{' '.join(args)}: the shared object was loaded"
assert not os.path.exists("r.h5")

# named .so, it is a plugin: loaded (the mark appears), described
p = st.run("info", "ok.so", env=ENV)
assert "tp_ctor" in p.stdout and os.path.exists(MARK), p.stdout
print("ok")
