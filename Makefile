# sarec -- plain Makefile.  `make` builds everything into build/ with the same layout as
# an installation (bin/, lib/sarec/plugins/, share/sarec/, include/), so the binary
# finds its plugins and data relative to itself in both places.
#
#   make              build the sarec binary, every plugin (.so) and the data files
#   make run          build and start the main job
#   make test         unit tests (cmocka), integration tests, then the TUI tests (tmux)
#   make bench        benchmarks (reports, never asserts)
#   make asan         the same build and tests under AddressSanitizer + UBSan, in build-asan/
#   make install      PREFIX=/usr/local DESTDIR=
#   make deps         install missing Debian packages (needs root)
#   V=1               show full commands

VERSION   := 0.1.0
PREFIX    ?= /usr/local
DESTDIR   ?=
B         ?= build

PKGS      := hdf5 msgpack lapacke openblas fftw3 plplot
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null)
CMOCKA_LIBS := $(shell pkg-config --libs cmocka 2>/dev/null)
NCURSES_CFLAGS := $(shell pkg-config --cflags ncursesw 2>/dev/null) -DNCURSES_WIDECHAR=1
NCURSES_LIBS   := $(shell pkg-config --libs ncursesw 2>/dev/null)

CC        ?= cc
OPT       ?= -O2 -g
WARN      := -Wall -Wextra -Werror -Wshadow -Wpointer-arith -Wstrict-prototypes \
             -Wmissing-prototypes -Wformat=2 -Wno-unused-parameter -Wno-format-truncation
CFLAGS_ALL := -std=c11 -D_GNU_SOURCE $(OPT) $(WARN) $(PKG_CFLAGS) -Iapp -Iplugins \
             -DSAREC_VERSION='"$(VERSION)"' $(EXTRA_CFLAGS) -MMD -MP
LDLIBS_ALL := $(PKG_LIBS) -ldl -lm $(EXTRA_LDFLAGS)

ifeq ($(V),1)
Q :=
else
Q := @
endif

# ---- the engine library (everything in app/ but main.c, plus the loader)
ENGINE_SRC := $(filter-out app/main.c,$(wildcard app/*.c)) plugins/loader.c
ENGINE_OBJ := $(patsubst %.c,$(B)/obj/%.o,$(ENGINE_SRC))
LIBSAREC   := $(B)/obj/libsarec.a
SAREC      := $(B)/bin/sarec

# ---- the terminal interface (ui/): linked into the sarec binary only, not libsarec
UI_SRC     := $(wildcard ui/*.c)
UI_OBJ     := $(patsubst %.c,$(B)/obj/%.o,$(UI_SRC))
$(UI_OBJ) $(B)/obj/app/main.o: CFLAGS_ALL += $(NCURSES_CFLAGS) -Iui

# ---- plugins: each folder listed here (that has sources) becomes
#      $(B)/lib/sarec/plugins/<folder>.so, from its own *.c and PLUGIN_SRC_<folder>
#      (shared sources compiled into each plugin that names them: plugins/mpk, the
#      MessagePack reader of the two file plugins, is not a plugin itself)
PLUGIN_LIST := plugins/plantfile plugins/lawfile plugins/turb_dryden plugins/turb_vonkarman \
               plugins/turb_conv models/typsec
PLUGIN_DIRS := $(foreach d,$(PLUGIN_LIST),$(if $(wildcard $(d)/*.c),$(d)))
PLUGIN_SO   := $(foreach d,$(PLUGIN_DIRS),$(B)/lib/sarec/plugins/$(notdir $(d)).so)
PLUGIN_SRC_plantfile := plugins/mpk/mpk.c
PLUGIN_SRC_lawfile := plugins/mpk/mpk.c
PLUGIN_LIBS_plantfile := $(shell pkg-config --libs msgpack 2>/dev/null)
PLUGIN_LIBS_lawfile := $(shell pkg-config --libs msgpack 2>/dev/null)
PLUGIN_LIBS_turb_dryden := -lm
PLUGIN_LIBS_turb_vonkarman := -lm
PLUGIN_LIBS_turb_conv := -lm
PLUGIN_LIBS_typsec := -lm

# ---- data: vehicle channel standards (*.std) and actuator tables (*.act)
STD_SRC   := $(sort $(wildcard models/standards/*.std) $(wildcard models/*/*.std))
STD_OUT   := $(sort $(foreach f,$(STD_SRC),$(B)/share/sarec/standards/$(notdir $(f))))
ACT_SRC   := $(wildcard models/actuators/*.act)
ACT_OUT   := $(foreach f,$(ACT_SRC),$(B)/share/sarec/actuators/$(notdir $(f)))
HEADER_OUT := $(B)/include/sarec_plugin.h

# ---- the plant-set generator and the plant sets it makes from models/s4t/*.desc
PLANTGEN_SRC := $(wildcard models/plantgen/*.c)
PLANTGEN     := $(B)/bin/sarec-plantgen
PLANT_DESC   := models/s4t/s4t-nominal.desc models/s4t/s4t-ballasted.desc models/s4t/s4t-alt.desc
PLANT_OUT    := $(patsubst models/s4t/%.desc,$(B)/share/sarec/plants/%.plant,$(PLANT_DESC))

# ---- shipped control laws: laws/*.txt (written by laws/design.py) packed by `sarec law pack`
LAW_SRC      := $(wildcard laws/*.txt)
LAW_OUT      := $(patsubst laws/%.txt,$(B)/share/sarec/laws/%.law,$(LAW_SRC))
LAW_STAMP    := $(B)/share/sarec/laws/.packed

# ---- tests
UNIT_SRC  := $(wildcard tests/unit/test_*.c)
UNIT_BIN  := $(patsubst tests/unit/%.c,$(B)/tests/%,$(UNIT_SRC))
TEST_PLUGIN_SRC := $(wildcard tests/plugins/*.c)
TEST_PLUGIN_SO  := $(patsubst tests/plugins/%.c,$(B)/tests/plugins/%.so,$(TEST_PLUGIN_SRC))

.PHONY: all run test unit integ bench asan install deps clean valgrind
all: $(SAREC) $(PLUGIN_SO) $(STD_OUT) $(ACT_OUT) $(HEADER_OUT) $(B)/share/pkgconfig/sarec-plugin.pc \
     $(PLANTGEN) $(PLANT_OUT) $(LAW_STAMP)

# fuzz harnesses (FUZZ_BIN, fuzz-bins, fuzz-replay): tests/fuzz/fuzz.mk
include tests/fuzz/fuzz.mk

$(B)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(CFLAGS_ALL) -c $< -o $@

$(B)/obj/pic/%.o: %.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC [so] $<")
	$(Q)$(CC) $(CFLAGS_ALL) -fPIC -fvisibility=hidden -c $< -o $@

$(LIBSAREC): $(ENGINE_OBJ)
	@$(if $(Q),echo "  AR      $@")
	$(Q)rm -f $@ && ar rcs $@ $^

$(SAREC): $(B)/obj/app/main.o $(UI_OBJ) $(LIBSAREC)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(OPT) $(EXTRA_CFLAGS) -o $@ $^ $(NCURSES_LIBS) $(LDLIBS_ALL)

$(PLANTGEN): $(patsubst %.c,$(B)/obj/%.o,$(PLANTGEN_SRC))
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(OPT) $(EXTRA_CFLAGS) -o $@ $^ $(LDLIBS_ALL)

# a set depends on its description and everything it includes (models/s4t/*.desc)
$(B)/share/sarec/plants/%.plant: models/s4t/%.desc $(wildcard models/s4t/*.desc models/s4t/*.inc) $(PLANTGEN)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  GEN     $@")
	$(Q)OPENBLAS_NUM_THREADS=1 $(PLANTGEN) $< -o $@

define plugin_rule
$(B)/lib/sarec/plugins/$(notdir $(1)).so: \
  $(patsubst %.c,$(B)/obj/pic/%.o,$(wildcard $(1)/*.c) $(PLUGIN_SRC_$(notdir $(1))))
	@mkdir -p $$(dir $$@)
	@$$(if $$(Q),echo "  LD [so] $$@")
	$$(Q)$$(CC) $$(OPT) $$(EXTRA_CFLAGS) -shared -o $$@ $$^ $$(PLUGIN_LIBS_$(notdir $(1))) $$(EXTRA_LDFLAGS)
endef
$(foreach d,$(PLUGIN_DIRS),$(eval $(call plugin_rule,$(d))))

$(B)/tests/plugins/%.so: tests/plugins/%.c plugins/sarec_plugin.h
	@mkdir -p $(dir $@)
	$(Q)$(CC) $(CFLAGS_ALL) -fPIC -fvisibility=hidden -shared -o $@ $< -lm $(EXTRA_LDFLAGS)

$(B)/share/sarec/standards/%.std: models/standards/%.std
	@mkdir -p $(dir $@)
	$(Q)cp $< $@
$(B)/share/sarec/standards/%.std: models/*/%.std
	@mkdir -p $(dir $@)
	$(Q)cp $< $@

# all laws at once, the folder emptied first: a law renamed by a new design leaves no
# stale .law behind
$(LAW_STAMP): $(LAW_SRC) $(SAREC) $(STD_OUT)
	$(Q)rm -rf $(dir $@) && mkdir -p $(dir $@)
	$(Q)for f in $(LAW_SRC); do \
	  $(if $(Q),echo "  LAW     $$f";) \
	  $(SAREC) law pack $$f -o $(dir $@)$$(basename $$f .txt).law --force > /dev/null || exit 1; \
	done; touch $@

$(B)/share/sarec/actuators/%.act: models/actuators/%.act
	@mkdir -p $(dir $@)
	$(Q)cp $< $@

$(HEADER_OUT): plugins/sarec_plugin.h
	@mkdir -p $(dir $@)
	$(Q)cp $< $@

$(B)/share/pkgconfig/sarec-plugin.pc: plugins/sarec-plugin.pc.in Makefile
	@mkdir -p $(dir $@)
	$(Q)sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' $< > $@

$(B)/tests/%: tests/unit/%.c $(LIBSAREC)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(CFLAGS_ALL) -o $@ $< $(LIBSAREC) $(CMOCKA_LIBS) $(LDLIBS_ALL)

# The main job: the terminal interface on the Ballasted S4T set with the shipped laws.
run: all
	$(SAREC) tui

# Unit tests print cmocka's summaries; integration tests print "N passed, N failed".
test: all $(UNIT_BIN) $(TEST_PLUGIN_SO) $(FUZZ_BIN)
	@fail=0; for t in $(UNIT_BIN); do \
	  SAREC_BUILD=$(B) OPENBLAS_NUM_THREADS=1 $$t || fail=1; done; \
	  SAREC_BUILD=$(B) OPENBLAS_NUM_THREADS=1 sh tests/integ/run.sh || fail=1; \
	  SAREC_BUILD=$(B) OPENBLAS_NUM_THREADS=1 sh tests/tui/run.sh || fail=1; \
	  SAREC_BUILD=$(B) sh tests/fuzz/replay.sh || fail=1; \
	  exit $$fail

bench: all
	OPENBLAS_NUM_THREADS=1 SAREC_BUILD=$(B) sh tests/bench/run.sh

asan:
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	$(MAKE) B=build-asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined" \
	  EXTRA_LDFLAGS="-fsanitize=address,undefined" test

# libFuzzer harnesses built with clang in build-fuzz/, each run FUZZ_SECONDS (tests/fuzz/run.sh)
fuzz:
	$(MAKE) B=build-fuzz CC=clang OPT="-O1 -g -fno-omit-frame-pointer" FUZZ_LIBFUZZER=1 \
	  EXTRA_CFLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -Wno-unknown-warning-option" \
	  EXTRA_LDFLAGS="-fsanitize=address,undefined" fuzz-bins
	sh tests/fuzz/run.sh build-fuzz $(FUZZ_SECONDS) $(FUZZ)

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/sarec/plugins \
	  $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/share/sarec/standards \
	  $(DESTDIR)$(PREFIX)/share/sarec/actuators $(DESTDIR)$(PREFIX)/share/sarec/plants \
	  $(DESTDIR)$(PREFIX)/share/pkgconfig $(DESTDIR)$(PREFIX)/share/man/man1 \
	  $(DESTDIR)$(PREFIX)/share/man/man5 $(DESTDIR)$(PREFIX)/share/man/man7
	install -m 755 $(SAREC) $(PLANTGEN) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 $(PLANT_OUT) $(DESTDIR)$(PREFIX)/share/sarec/plants/
	$(if $(LAW_OUT),install -d $(DESTDIR)$(PREFIX)/share/sarec/laws && \
	  install -m 644 $(LAW_OUT) $(DESTDIR)$(PREFIX)/share/sarec/laws/)
	install -m 755 $(PLUGIN_SO) $(DESTDIR)$(PREFIX)/lib/sarec/plugins/
	install -m 644 plugins/sarec_plugin.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 $(STD_OUT) $(DESTDIR)$(PREFIX)/share/sarec/standards/
	$(if $(ACT_OUT),install -m 644 $(ACT_OUT) $(DESTDIR)$(PREFIX)/share/sarec/actuators/)
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' plugins/sarec-plugin.pc.in \
	  > $(DESTDIR)$(PREFIX)/share/pkgconfig/sarec-plugin.pc
	chmod 644 $(DESTDIR)$(PREFIX)/share/pkgconfig/sarec-plugin.pc
	install -m 644 man/*.1 $(DESTDIR)$(PREFIX)/share/man/man1/
	install -m 644 man/*.5 $(DESTDIR)$(PREFIX)/share/man/man5/
	install -m 644 man/*.7 $(DESTDIR)$(PREFIX)/share/man/man7/

# valgrind memcheck over a representative set of commands (a few minutes; tests/valgrind.sh)
valgrind: all
	SAREC_BUILD=$(B) sh tests/valgrind.sh

deps:
	sh tools/deps.sh

clean:
	rm -rf build build-asan build-fuzz

-include $(shell find $(B) -name '*.d' 2>/dev/null)
