"""Every example runs as written (issue 13; DESIGN.md section 8): the commands of README.md's
```sh blocks and of the EXAMPLES section of every man page, in order, one temporary folder
per document, with the build's bin/ first on PATH (as after `make install`).

How a block is read:
  * a block whose first line is `# NAME` (a file name, nothing else) and that has no `$ `
    prompt is the contents of the file NAME, written into the folder;
  * in a block with `$ ` prompts the commands are the prompted lines (and the lines a
    trailing backslash continues); the other lines are the output shown, which must appear
    in what the command prints (standard output and error, in order, spacing aside), with
    `...` standing for what the page leaves out;
  * in any other block, every line but blank ones and `# comments` is a command (or
    continues one).
Every command must exit 0.  README's first block (`make deps && make run`, `make deps &&
make test`) is the only thing not run: it is this suite, and the TUI that tests/tui drives.

SAREC_TOP names the tree whose documents are read (tests/integ/run.sh sets it), so running
this test on a copy of the tree with a broken example shows it failing.
"""
import os
import re
import subprocess
import sys
import tempfile

TOP = os.environ["SAREC_TOP"]
BUILD = os.path.abspath(os.environ["SAREC_BUILD"])
SETUP = ["make deps && make run", "make deps && make test"]  # README's fresh-machine block
ENV = dict(os.environ, PATH=os.path.join(BUILD, "bin") + os.pathsep + os.environ["PATH"])


def deroff(line):
    """A line of an .EX block as it reads on the page."""
    for a, b in (("\\-", "-"), ("\\e", "\\"), ("\\(ha", "^"), ("\\(aq", "'"), ("\\(dq", '"'),
                 ("\\&", ""), ("\\fI", ""), ("\\fB", ""), ("\\fR", ""), ("\\fP", "")):
        line = line.replace(a, b)
    return line


def readme_blocks(path):
    blocks, cur = [], None
    for line in open(path):
        line = line.rstrip("\n")
        if cur is None and line.startswith("```"):
            cur = [] if line.strip() == "```sh" else "other"
            if cur == "other":
                raise AssertionError(f"{path}: a code block that is not ```sh: {line!r}")
        elif cur is not None and line.startswith("```"):
            blocks.append(cur)
            cur = None
        elif cur is not None:
            cur.append(line)
    return blocks


def man_blocks(path):
    """The .EX blocks of the EXAMPLES section."""
    blocks, cur, on = [], None, False
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith(".SH"):
            on = line.strip() == ".SH EXAMPLES"
        elif on and line.startswith(".EX"):
            cur = []
        elif on and line.startswith(".EE"):
            blocks.append(cur)
            cur = None
        elif cur is not None:
            cur.append(deroff(line))
    return blocks


def commands(block):
    """[(command, shown output or None)] of a block of commands."""
    prompted = any(l.startswith("$ ") for l in block)
    out, cont = [], False
    for line in block:
        if cont:
            out[-1][0].append(line)
            is_cmd = True
        elif prompted and line.startswith("$ "):
            out.append(([line[2:]], []))
            is_cmd = True
        elif prompted:
            assert out, f"output before the first command: {line!r}"
            out[-1][1].append(line)
            is_cmd = False
        elif line.strip() and not line.lstrip().startswith("#"):
            out.append(([line], None))
            is_cmd = True
        else:
            is_cmd = False
        cont = is_cmd and line.endswith("\\")
    return [("\n".join(c), "\n".join(o) if o is not None else None) for c, o in out]


def shown_in(shown, got):
    """1 if the pieces of the shown output (split at ...) appear in got in order."""
    flat = " ".join(got.split())
    pos = 0
    for piece in shown.split("..."):
        piece = " ".join(piece.split())
        if not piece:
            continue
        k = flat.find(piece, pos)
        if k < 0:
            return piece
        pos = k + len(piece)
    return None


def run_doc(doc, blocks):
    ran = 0
    with tempfile.TemporaryDirectory(prefix="sarec-docs-") as d:
        for block in blocks:
            m = re.match(r"^# (\S+\.\w+)$", block[0]) if block else None
            if m and not any(l.startswith("$ ") for l in block):
                with open(os.path.join(d, m.group(1)), "w") as f:
                    f.write("\n".join(block) + "\n")
                print(f"{doc}: wrote {m.group(1)}")
                continue
            for cmd, shown in commands(block):
                p = subprocess.run(cmd, shell=True, executable="/bin/sh", cwd=d, env=ENV,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                   timeout=600)
                one = " ".join(cmd.split())
                print(f"{doc}: exit {p.returncode}: {one}")
                if p.returncode != 0:
                    sys.stdout.write(p.stdout[-3000:])
                    raise AssertionError(f"{doc}: example failed (exit {p.returncode}): {one}")
                if shown:
                    miss = shown_in(shown, p.stdout)
                    if miss:
                        sys.stdout.write(p.stdout[-3000:])
                        raise AssertionError(f"{doc}: {one}: the page shows {miss!r}, "
                                             "the command does not print it")
                ran += 1
    return ran


readme = readme_blocks(os.path.join(TOP, "README.md"))
assert readme and [l for l in readme[0] if l.strip()] and \
    [l.split("#")[0].strip() for l in readme[0] if l.strip()] == SETUP, readme[0]
total = run_doc("README.md", readme[1:])
assert total >= 9, f"README.md: only {total} commands run"
for name in sorted(os.listdir(os.path.join(TOP, "man"))):
    blocks = man_blocks(os.path.join(TOP, "man", name))
    if blocks:
        n = run_doc(name, blocks)
        assert n > 0, name
        total += n
print(f"{total} example commands ran as written")
print("ok")
