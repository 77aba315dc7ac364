"""srcmap.py -- a map of sarec's C sources for the architecture tests (t_arch.py,
t_funclen.py): which room each file is in, what it includes, which functions it defines
(with their lines) and which functions defined in other files it calls.

The sources follow one layout (DESIGN.md section 7, clang-format): a function definition
starts at column 0 with its return type and name, its body opens with `{` alone at column 0
and closes with `}` alone at column 0 -- or the whole definition is one line.  That is what is parsed; a test counts what it finds,
so a change of style shows up as too few functions, not as a silent pass.
"""
import os
import re

# rooms, from the top down; a room may use the rooms after it in ALLOWED only
ROOMS = [("app/cli/", "cli"), ("ui/", "ui"), ("app/analysis/", "analysis"),
         ("app/engine/", "engine"), ("plugins/", "plugins"), ("models/plantgen/", "plantgen"),
         ("models/typsec/", "plugins")]
ALLOWED = {
    "cli": {"cli", "ui", "analysis", "engine", "abi"},
    "ui": {"ui", "analysis", "engine", "abi"},
    "analysis": {"analysis", "engine", "abi"},
    "engine": {"engine", "abi"},
    "plugins": {"plugins", "abi"},
    "plantgen": {"plantgen"},
}
# the one public header of each room (what other rooms may include)
PUBLIC = {"engine": "app/engine/sarec_engine.h", "analysis": "app/analysis/sarec_analysis.h",
          "ui": "ui/tui.h", "abi": "plugins/sarec_plugin.h"}

KEYWORDS = {"if", "for", "while", "switch", "return", "sizeof", "defined", "do", "else",
            "case", "goto", "typedef", "__attribute__", "_Static_assert", "offsetof",
            "va_arg", "va_start", "va_end", "alignof", "_Alignof", "__typeof__", "typeof"}


def room_of(path):
    if path in ("plugins/sarec_plugin.h", "plugins/sarec_lawname.h"):
        return "abi"  # the plugin ABI and the law naming convention it carries
    for prefix, room in ROOMS:
        if path.startswith(prefix):
            return room
    return None


def sources(top):
    """Every .c and .h of the product (not tests), relative to top."""
    out = []
    for d in ("app", "ui", "plugins", "models"):
        for dirpath, _, files in os.walk(os.path.join(top, d)):
            for f in files:
                if f.endswith((".c", ".h")):
                    out.append(os.path.relpath(os.path.join(dirpath, f), top))
    return sorted(out)


def strip_comments(text):
    """C text with comments and string/char literals blanked (line numbers kept)."""
    def blank(m):
        return re.sub(r"[^\n]", " ", m.group(0))
    return re.sub(r'/\*.*?\*/|//[^\n]*|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', blank,
                  text, flags=re.S)


def functions(text):
    """[(name, is_static, first_line, last_line, body)] of the definitions in C text."""
    lines = text.split("\n")
    out = []
    i = 0
    one = re.compile(r"^(static\s+)?(?:inline\s+)?[A-Za-z_][\w \*]*?[\s\*]?([A-Za-z_]\w*)\s*"
                     r"\([^;{]*\)\s*\{(.*)\}\s*$")
    while i < len(lines):
        m1 = one.match(lines[i])
        if m1 and not re.match(r"^(struct|union|enum|typedef)\b", lines[i]):
            out.append((m1.group(2), bool(m1.group(1)), i + 1, i + 1, m1.group(3)))
            i += 1
        elif lines[i] == "{" and i > 0:
            # the head: back to the line at column 0 that starts the declaration
            j = i - 1
            while j > 0 and (lines[j][:1] in (" ", "\t") or lines[j] == ""):
                j -= 1
            head = " ".join(lines[j:i])
            m = re.match(r"^(static\s+)?(?:inline\s+)?[A-Za-z_][\w \*]*?[\s\*]?([A-Za-z_]\w*)\s*\(",
                         head)
            k = i + 1
            while k < len(lines) and lines[k] != "}":
                k += 1
            if m and not re.match(r"^(struct|union|enum|typedef)\b", head) and "=" not in \
                    head.split("(")[0]:
                out.append((m.group(2), bool(m.group(1)), j + 1, k + 1,
                            "\n".join(lines[i:k + 1])))
            i = k + 1
        else:
            i += 1
    return out


def includes(text):
    return re.findall(r'^\s*#\s*include\s+"([^"]+)"', text, re.M)


class Tree:
    def __init__(self, top):
        self.top = top
        self.files = sources(top)
        self.text = {}
        self.incs = {}  # the "..." includes of each file
        self.funcs = {}
        for f in self.files:
            raw = open(os.path.join(top, f), errors="replace").read()
            self.text[f] = strip_comments(raw)
            self.incs[f] = includes(re.sub(r"/\*.*?\*/", " ", raw, flags=re.S))
            self.funcs[f] = functions(self.text[f]) if f.endswith(".c") else []
        self.by_base = {}
        for f in self.files:
            self.by_base.setdefault(os.path.basename(f), []).append(f)
        # where each public (non-static) function is defined
        self.defined = {}
        for f in self.files:
            for name, static, *_ in self.funcs[f]:
                if not static:
                    self.defined.setdefault(name, []).append(f)

    def header(self, including, name):
        """The file an #include "name" of file including refers to (None: not ours)."""
        here = os.path.normpath(os.path.join(os.path.dirname(including), name))
        if here in self.text:
            return here
        cands = [f for f in self.files if f.endswith("/" + name) or f == name]
        return cands[0] if len(cands) == 1 else (cands[0] if cands else None)

    def calls(self, f):
        """{name: defining file} of the functions f calls that another file defines."""
        own = {name for name, *_ in self.funcs[f]}
        out = {}
        for name, static, a, b, body in self.funcs[f]:
            for callee in set(re.findall(r"\b([A-Za-z_]\w*)\s*\(", body)):
                if callee in KEYWORDS or callee in own:
                    continue
                where = [d for d in self.defined.get(callee, []) if d != f]
                if len(where) == 1:
                    out[callee] = where[0]
        return out


def module(path):
    """foo.c and foo.h are one module: app/engine/foo."""
    return os.path.splitext(path)[0]
