# Before install, the example plant plugin of sarec-plugin(7) builds with the flags of
# the build tree's relocatable pkg-config file (build/lib/pkgconfig) and the built binary
# loads it.  `make install` into a DESTDIR puts the binary, the plugins, the header, the
# pkg-config file (naming the real prefix), the standards and the man pages in place; the
# example builds with one cc command against the installed header only, and with the
# installed pkg-config file, and the installed binary (finding its data and plugins
# through SAREC_DATADIR and SAREC_PLUGINDIR) describes and runs it; the Python example of
# sarec-files(5) writes a .plant file the installed plantfile plugin reads; every page
# renders without warnings.  `make uninstall` with the same PREFIX and DESTDIR then
# leaves no file in the DESTDIR, and none of sarec's own folders.
set -e
root=$PWD/root
usr=$root/usr
fail() { echo "t_install: $*"; exit 1; }
# the example between BEGIN EXAMPLE and END EXAMPLE of a sarec-plugin(7) source, unescaped
example() {
  sed -n '/^\.\\" BEGIN EXAMPLE/,/^\.\\" END EXAMPLE/p' "$1" |
    sed -e '/^\./d' -e 's/\\-/-/g' -e "s/\\\\(aq/'/g" -e 's/\\e/\\/g'
}
command -v pkg-config > /dev/null || fail "no pkg-config (tools/deps.sh)"

# ---- before install: the build tree's pkg-config file
example "$SAREC_TOP/man/sarec-plugin.7" > myplant-build.c
[ -s myplant-build.c ] || fail "no example in $SAREC_TOP/man/sarec-plugin.7"
pcb=$SAREC_BUILD/lib/pkgconfig/sarec-plugin.pc
[ -s "$pcb" ] || fail "no $pcb"
grep -q '^prefix=${pcfiledir}/' "$pcb" || fail "$pcb is not relative to \${pcfiledir}: $(grep '^prefix=' "$pcb")"
flags=$(PKG_CONFIG_PATH="$SAREC_BUILD/lib/pkgconfig" pkg-config --cflags --libs sarec-plugin)
echo "pkg-config (build tree): $flags"
case $flags in *"-I$SAREC_BUILD/lib/pkgconfig/../../include "*) ;;
  *) fail "build-tree flags do not point into $SAREC_BUILD: $flags" ;; esac
cc $flags -o myplant-build.so myplant-build.c ||
  fail "the example does not build with the build tree's pkg-config flags"
"$SAREC" info ./myplant-build.so > info-build.txt ||
  { cat info-build.txt; fail "sarec info myplant-build.so (built against the build tree) failed"; }
grep -q '^plant set *myplant$' info-build.txt || fail "sarec info does not name the plant set"
# relocatable: a copy of the tree's include/ and lib/pkgconfig/ elsewhere gives flags into it
mkdir -p moved/lib && cp -r "$SAREC_BUILD/include" moved/ && cp -r "$SAREC_BUILD/lib/pkgconfig" moved/lib/
flags=$(PKG_CONFIG_PATH="$PWD/moved/lib/pkgconfig" pkg-config --cflags sarec-plugin)
case $flags in "-I$PWD/moved/lib/pkgconfig/../../include "*) ;;
  *) fail "the moved pkg-config file does not follow its folder: $flags" ;; esac

make -C "$SAREC_TOP" install PREFIX=/usr DESTDIR="$root" B="$SAREC_BUILD" \
  > make.log 2>&1 || { tail -n 30 make.log; fail "make install failed"; }

# ---- what is installed
[ -x "$usr/bin/sarec" ] || fail "no executable usr/bin/sarec"
for f in lib/sarec/plugins/plantfile.so lib/sarec/plugins/typsec.so \
         include/sarec_plugin.h lib/pkgconfig/sarec-plugin.pc \
         share/sarec/standards/s4t.std share/sarec/standards/typsec.std \
         share/man/man1/sarec.1 share/man/man5/sarec-files.5 \
         share/man/man7/sarec-plugin.7; do
  [ -s "$usr/$f" ] || fail "usr/$f not installed"
done
grep -qx 'prefix=/usr' "$usr/lib/pkgconfig/sarec-plugin.pc" ||
  fail "sarec-plugin.pc does not say prefix=/usr: $(grep '^prefix=' "$usr/lib/pkgconfig/sarec-plugin.pc")"

# ---- the example plugin of sarec-plugin(7): extract, unescape, build against the
# installed header only
man7=$usr/share/man/man7/sarec-plugin.7
example "$man7" > myplant.c
[ -s myplant.c ] || fail "no example between BEGIN EXAMPLE and END EXAMPLE in $man7"
grep -q 'sarec_plugin_entry' myplant.c || fail "the extracted example has no entry point"
if grep -n '\\[(f*]' myplant.c; then fail "roff escapes left in the extracted example"; fi
cc -std=c99 -Wall -Wextra -Werror -shared -fPIC -fvisibility=hidden -I"$usr/include" \
  -o myplant.so myplant.c || { cat -n myplant.c; fail "the example does not build"; }
if command -v nm > /dev/null; then
  exported=$(nm -D --defined-only myplant.so | awk '$2 == "T" { print $3 }')
  [ "$exported" = sarec_plugin_entry ] || fail "myplant.so exports: $exported"
fi
flags=$(PKG_CONFIG_PATH="$usr/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$root" \
  pkg-config --cflags --libs sarec-plugin)
echo "pkg-config (installed): $flags"
cc $flags -o myplant-pc.so myplant.c || fail "the example does not build with pkg-config flags"
cmp -s myplant.c myplant-build.c || fail "the installed sarec-plugin(7) example differs from the source's"

# ---- the installed binary with its installed data and plugins
export SAREC_DATADIR="$usr/share/sarec" SAREC_PLUGINDIR="$usr/lib/sarec/plugins"
"$usr/bin/sarec" info myplant.so > info.txt || { cat info.txt; fail "sarec info myplant.so failed"; }
cat info.txt
grep -q '^plant set *myplant$' info.txt || fail "sarec info does not name the plant set"
grep -q "^standard *S4T ($SAREC_DATADIR/standards/s4t.std)" info.txt ||
  fail "sarec info did not read the installed S4T standard"
"$usr/bin/sarec" run --plant ./myplant.so --point 0,1 --duration 1 --out r.h5 ||
  fail "sarec run on myplant.so failed"
"$usr/bin/sarec" info r.h5 > rec.txt || { cat rec.txt; fail "sarec info r.h5 failed"; }
grep -q '^  status *completed$' rec.txt || fail "record not completed: $(grep status rec.txt)"
grep -q '^  n_samples *1000$' rec.txt || fail "record does not hold 1000 samples"
"$usr/bin/sarec" info ./myplant-pc.so > info-pc.txt ||
  { cat info-pc.txt; fail "sarec info myplant-pc.so (built with the installed .pc) failed"; }
grep -q '^plant set *myplant$' info-pc.txt || fail "sarec info myplant-pc.so does not name the plant set"

# ---- the Python example of sarec-files(5), read by the installed plantfile plugin
if /usr/bin/python3 -c 'import msgpack' 2> /dev/null; then
  sed -n '/^\.\\" BEGIN PYTHON EXAMPLE/,/^\.\\" END PYTHON EXAMPLE/p' \
    "$usr/share/man/man5/sarec-files.5" |
    sed -e '/^\./d' -e 's/\\-/-/g' -e "s/\\\\(aq/'/g" -e 's/\\e/\\/g' > lag.py
  /usr/bin/python3 lag.py || { cat -n lag.py; fail "the sarec-files(5) example failed"; }
  "$usr/bin/sarec" run --plant lag.plant --mach 0.5 --q 25 --excite sine:HT:1:2 \
    --duration 1 --out lag.h5 || fail "sarec run on lag.plant failed"
else
  echo "no python3-msgpack: sarec-files(5) example not run"
fi

# ---- shipped sets and laws by name, from another folder, with the installed binary alone
mkdir -p elsewhere
( cd elsewhere && env -u SAREC_DATADIR -u SAREC_PLUGINDIR -u SAREC_PATH "$usr/bin/sarec" run \
    --plant s4t-ballasted --mach 0.95 --q 50 --law1 SarecFSS_B_m095q055_v1 \
    --set cmd_fdbk=closed --duration 0.5 --out n.h5 ) || fail "run by names (installed) failed"
real=$(cd "$usr" && pwd -P)
"$usr/bin/sarec" info elsewhere/n.h5 > names.txt
grep -q "plant_source = $real/share/sarec/plants/s4t-ballasted.plant$" names.txt &&
  grep -q "sys1_source = $real/share/sarec/laws/SarecFSS_B_m095q055_v1.law$" names.txt ||
  { grep _source names.txt; fail "the record does not name the installed files"; }
echo "names: s4t-ballasted and SarecFSS_B_m095q055_v1 found in $real/share/sarec"

# ---- the pages render without warnings, and the rendered example is the same C
if command -v man > /dev/null; then
  loc=C
  if locale -a 2> /dev/null | grep -qix 'c\.utf-\{0,1\}8'; then loc=C.UTF-8; fi
  for page in man1/sarec.1 man5/sarec-files.5 man7/sarec-plugin.7; do
    w=$(LC_ALL=$loc MANWIDTH=80 man --warnings -l "$usr/share/man/$page" 2>&1 > /dev/null)
    [ -z "$w" ] || fail "man warns about $page: $w"
  done
  LC_ALL=$loc MANWIDTH=120 man -l "$man7" |
    awk '/\/\* myplant\.c -- / { on = 1 }
         on { sub(/^       /, ""); print }
         on && /return &API\.hdr;/ { last = 1; next }
         last && /^}$/ { exit }' > rendered.c
  diff myplant.c rendered.c || fail "the example as man renders it ($loc) differs from the source"
else
  echo "no man: pages not rendered"
fi

# ---- make uninstall: every file gone, and sarec's own folders
make -C "$SAREC_TOP" uninstall PREFIX=/usr DESTDIR="$root" B="$SAREC_BUILD" \
  > uninstall.log 2>&1 || { tail -n 30 uninstall.log; fail "make uninstall failed"; }
left=$(find "$root" ! -type d)
[ -z "$left" ] || fail "make uninstall left files: $left"
for d in lib/sarec share/sarec; do
  [ ! -e "$usr/$d" ] || fail "make uninstall left usr/$d"
done
echo "after uninstall, folders only: $(cd "$root" && find . -mindepth 1 | sort | tr '\n' ' ')"
echo "t_install: ok"
