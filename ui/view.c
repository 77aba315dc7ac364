/* view.c -- drawing the TUI screen: status panel, scopes, message line, key legend, help. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sarec_engine.h"
#include "tui_int.h"

attr_t tui_pair(const tui *t, int pair) { return t->color ? COLOR_PAIR(pair) : A_NORMAL; }

attr_t tui_group_attr(const tui *t, const char *g)
{
    if (!t->color || !g)
        return A_NORMAL;
    if (!strcmp(g, "CMD") || !strcmp(g, "EXC") || !strcmp(g, "CLO"))
        return COLOR_PAIR(CP_CMD);
    if (!strcmp(g, "POS") || !strcmp(g, "RAT") || !strcmp(g, "ACC"))
        return COLOR_PAIR(CP_POS);
    if (!strcmp(g, "TURB") || !strcmp(g, "WG") || !strcmp(g, "WGDOT") || !strcmp(g, "NOISE"))
        return COLOR_PAIR(CP_TURB);
    if (!strcmp(g, "SAT"))
        return A_NORMAL;
    return COLOR_PAIR(CP_STATE);
}

/* printf at (y, x), clipped to the screen width. */
static void put(int y, int x, attr_t a, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static void put(int y, int x, attr_t a, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    int room = COLS - x;
    if (room <= 0 || y < 0 || y >= LINES)
        return;
    attrset(a);
    mvaddnstr(y, x, buf, room);
    attrset(A_NORMAL);
}

static const char *pace_word(double pace, char *buf, size_t len)
{
    if (pace <= 0)
        return "max";
    snprintf(buf, len, "%gx", pace);
    return buf;
}

/* The open-loop flutter q of the shown plant and Mach and the margin of q to it. */
static void flutter_text(const tui *t, const eng_info *in, char *buf, size_t len)
{
    const fl_state *f = &t->fl;
    const fl_result *r = &f->res;
    if (f->state == FL_COMPUTING || f->state == FL_NONE)
        snprintf(buf, len, "flutter computing");
    else if (f->state == FL_FAILED)
        snprintf(buf, len, "flutter n/a");
    else if (r->found)
        snprintf(buf, len, "flutter %.2f psf  q/qf %.2f", r->q_psf, in->q_psf / r->q_psf);
    else if (r->n_unstable0)
        snprintf(buf, len, "flutter: unstable at q0");
    else
        snprintf(buf, len, "flutter none in grid (q<=%g)", r->q_max);
}

/* Row 0: " sarec VERSION  SOURCE" and "[STATE]" at the right edge; a source too long for
 * the room between them loses its beginning ("..." in its place), never the state. */
static void draw_title(const char *source, const char *state, attr_t head)
{
    char left[64], cut[1100];
    snprintf(left, sizeof left, " sarec %s  ", SAREC_VERSION);
    int right = (int)strlen(state) + 3; /* "[state] " */
    int room = COLS - (int)strlen(left) - right - 1;
    size_t n = strlen(source);
    if (room < 8)
        source = "";
    else if (n > (size_t)room) {
        snprintf(cut, sizeof cut, "...%s", source + n - (size_t)(room - 3));
        source = cut;
    }
    attrset(head);
    mvhline(0, 0, ' ', COLS);
    put(0, 0, head, "%s%s", left, source);
    put(0, COLS - right > 0 ? COLS - right : 0, head, "[%s]", state);
}

/* Status panel rows 0..8; returns the first free row. */
static int draw_status(tui *t, double now)
{
    ss_session *s = &t->s;
    eng_info in = {0};
    if (s->eng)
        eng_get_info(s->eng, &in);
    attr_t head = t->color ? COLOR_PAIR(CP_HEAD) | A_BOLD : A_REVERSE;
    const char *st = ss_state_name(s->state);
    draw_title(s->eng ? in.plant_source : "(no plant set loaded)", st, head);
    int y = 1;
    if (!s->eng) {
        put(y++, 0, A_NORMAL, "Plant (none)  -- :--plant FILE --mach M --q Q loads one");
        y += 3;
    } else {
        put(y++, 0, A_BOLD, "Plant %s", in.plant_name);
        put(y - 1, 7 + (int)strlen(in.plant_name) + 2, A_NORMAL, "config %s", in.plant_configuration);
        char point[48];
        if (in.im >= 0)
            snprintf(point, sizeof point, "grid point %d,%d", in.im, in.iq);
        else
            snprintf(point, sizeof point, "%s", in.computed ? "computed" : "interpolated");
        char fl[96];
        flutter_text(t, &in, fl, sizeof fl);
        put(y++, 0, A_NORMAL, "Mach %.3f  q %.1f psf  (%s)  %s", in.mach, in.q_psf, point, fl);
        int law = !strcmp(ss_flag(s, "law"), "2");
        for (int l = 0; l < 2; l++)
            put(y++, 0, law == l ? A_BOLD : A_NORMAL, "SYS%d %s%s", l + 1,
                in.law_name[l] ? in.law_name[l] : "(none)", law == l ? "  <- active" : "");
    }
    /* every flag, by name=value, wrapped */
    char fl[512] = "";
    for (int f = 0; f < FL_N; f++)
        snprintf(fl + strlen(fl), sizeof fl - strlen(fl), "%s%s=%s", f ? " " : "", flag_name(f),
                 ss_flag(s, flag_name(f)));
    int x = 0;
    for (char *p = fl; *p;) {
        size_t wlen = strcspn(p, " ");
        if (x && x + (int)wlen > COLS) {
            y++;
            x = 0;
        }
        put(y, x, A_NORMAL, "%.*s", (int)wlen, p);
        x += (int)wlen + 1;
        p += wlen;
        while (*p == ' ')
            p++;
    }
    y++;
    char pw[16];
    double dur = s->eng ? in.duration : s->conf.duration;
    put(y++, 0, A_NORMAL, "Run %-9s t %7.2f / %.2f s  RT %5.2fx  pace %s%s  seed %s", st,
        ss_sim_time(s), dur, ss_rt_factor(s, now), pace_word(s->pace, pw, sizeof pw),
        s->lagging ? " (lagging)" : "",
        s->conf.seed_clock ? "clock" : s->conf.seed == 0 ? "0 (check case)" : "fixed");
    char sat[256] = "";
    for (int j = 0; j < s->n_sat && s->eng && !s->eng_is_preview; j++)
        snprintf(sat + strlen(sat), sizeof sat - strlen(sat), " %s %llu",
                 eng_channel_name(s->eng, s->sat_idx[j]), (unsigned long long)s->sat_count[j]);
    const char *out = s->out_used[0] && !s->eng_is_preview ? s->out_used
                      : s->conf.out[0]                     ? s->conf.out
                                                           : "run-<UTC time>.h5 (at start)";
    put(y++, 0, A_NORMAL, "Out %s  SAT%s", out, sat[0] ? sat : " (none yet)");
    char ex[512] = "";
    for (int i = 0; i < s->conf.n_excite; i++)
        snprintf(ex + strlen(ex), sizeof ex - strlen(ex), "%s%s", i ? " " : "", s->conf.excite[i]);
    put(y++, 0, A_NORMAL, "Excite %s%s", ex[0] ? ex : "none",
        s->conf_pending ? "   [changed settings apply at the next start]" : "");
    return y;
}

static void draw_scopes(tui *t, int y0, int h)
{
    if (t->nsc == 0 || h < 2) {
        put(y0, 0, A_NORMAL, "(no scopes: a adds one)");
        return;
    }
    int each = h / t->nsc;
    if (each < 2) {
        each = 2;
    }
    for (int i = 0; i < t->nsc && y0 + (i + 1) * each <= y0 + h; i++) {
        sc_scope *sc = &t->sc[i];
        int y = y0 + i * each;
        attr_t a = tui_group_attr(t, sc->group);
        double sh = sc_scale_in_use(sc);
        put(y, 0, (i == t->sel ? A_BOLD : A_NORMAL) | a, "%c%s [%s] %s%g%s  %g s  %s",
            i == t->sel ? '>' : ' ', sc->chan >= 0 ? sc->name : "-", sc->unit,
            t->utf8 ? "\u00b1" : "+/-", sh, sc->scale > 0 ? "" : " auto", sc->window_s,
            t->sweep ? "sweep" : "scroll");
        sc_draw(sc, stdscr, y + 1, 1, each - 1, COLS - 2, t->utf8, t->sweep, a);
    }
}

/* htop-style legend: key, then its label in reverse video. */
static void draw_footer(tui *t)
{
    /* in screen order, each with its rank: the lowest ranks that fit are shown */
    static const struct { const char *key, *label; int rank; } keys[] = {
        {"?", "Help", 0},     {"r", "Run", 2},       {"p", "Pause", 3},    {"x", "Stop", 4},
        {"c", "CMD", 10},     {"n", "SEN", 11},      {"l", "SYS", 12},     {"e", "Exc", 13},
        {"t", "Turb", 14},    {"+-", "Pace", 15},    {":", "Opts", 9},     {"o", "Plant", 5},
        {"L", "Law", 6},      {"S", "Save", 7},      {"f", "PSD", 8},      {"q", "Quit", 1},
        {"b", "Diagram", 16}, {"a/k", "Scope", 17},  {"<>", "Chan", 18},   {"z/Z", "Scale", 19},
        {"w/W", "Window", 20}, {"d", "Duration", 21}, {"s", "Seed", 22}};
    enum { NK = sizeof keys / sizeof keys[0] };
    int show[NK] = {0}, used = 0;
    for (int rank = 0; rank < NK; rank++)
        for (int i = 0; i < NK; i++)
            if (keys[i].rank == rank) {
                int w = (int)(strlen(keys[i].key) + strlen(keys[i].label)) + 1;
                if (used + w <= COLS + 1) {
                    show[i] = 1;
                    used += w;
                }
            }
    int y = LINES - 1, x = 0;
    attr_t lab = t->color ? COLOR_PAIR(CP_LABEL) : A_REVERSE;
    move(y, 0);
    clrtoeol();
    for (int i = 0; i < NK; i++) {
        if (!show[i])
            continue;
        int w = (int)(strlen(keys[i].key) + strlen(keys[i].label)) + 1;
        put(y, x, A_BOLD, "%s", keys[i].key);
        put(y, x + (int)strlen(keys[i].key), lab, "%s", keys[i].label);
        x += w;
    }
}

static void draw_help(tui *t)
{
    static const char *const lines[] = {
        "sarec TUI keys",
        "",
        " r F5   start a run          p space F6  pause / resume",
        " x F7   stop the run         q F10       quit (asks during a run)",
        " c      CMD feedback path    n           SEN feedback path",
        " l 1 2  SYS1 / SYS2          e           excitation on/off",
        " t      turbulence on/off    T           turbulence model (next start)",
        " E      excitation preset (next start)   d D  duration   s  seed 0/clock",
        " + = -  pace 1x 2x 5x 10x max   ^L          redraw the screen",
        " a k Del add / remove scope  Tab [ ]     select scope",
        " <> ,.  scope channel        z Z A       scale in / out / auto",
        " w W    time window          m           sweep / scroll",
        " o      open a plant set     L           law for SYS1/SYS2 (Tab)",
        " S      save last record as      f           spectrum of the selected",
        "                                             scope's channel (w W: Hz)",
        " b      block diagram        :           run options, e.g.",
        "        :--mach 0.95 --q 50   :--plant FILE   :--law1 FILE",
        "        :--set turb_sel=conv  :--excite SPEC  :--out FILE",
        "",
        "any key closes this help (? h F1 open it; ^C quits as q does)"};
    int n = (int)(sizeof lines / sizeof lines[0]), w = 72;
    int h = n + 2, y0 = (LINES - h) / 2, x0 = (COLS - w) / 2;
    if (y0 < 0)
        y0 = 0;
    if (x0 < 0)
        x0 = 0;
    for (int i = 0; i < h && y0 + i < LINES; i++) {
        move(y0 + i, x0);
        attrset(A_REVERSE);
        for (int c = 0; c < w && x0 + c < COLS; c++)
            addch(' ');
        if (i >= 1 && i <= n)
            put(y0 + i, x0 + 2, A_REVERSE, "%s", lines[i - 1]);
    }
    attrset(A_NORMAL);
}

void tui_draw(tui *t, double now)
{
    erase();
    if (LINES < 10 || COLS < 40) {
        put(0, 0, A_NORMAL, "sarec: terminal too small (%dx%d; 80x24 or more)", COLS, LINES);
        wnoutrefresh(stdscr);
        return;
    }
    int y = draw_status(t, now);
    int body = LINES - 2 - y;
    if (t->pk.mode)
        pk_draw(t, y, body);
    else if (t->diagram)
        tui_draw_diagram(t, y, body, COLS);
    else if (t->spectrum && t->nsc)
        sp_draw(&t->sp, &t->sc[t->sel], stdscr, y, body, COLS, t->utf8,
                tui_group_attr(t, t->sc[t->sel].group));
    else
        draw_scopes(t, y, body);
    int ml = LINES - 2;
    move(ml, 0);
    clrtoeol();
    if (t->editing)
        put(ml, 0, A_NORMAL, ":%s", t->line);
    else if (t->prompt == PR_SAVE)
        put(ml, 0, A_NORMAL, "save record as: %s", t->pline);
    else if (t->prompt == PR_OVERWRITE)
        put(ml, 0, A_BOLD, "%s exists: overwrite? (y/n)", t->save_to);
    else if (t->confirm_quit)
        put(ml, 0, A_BOLD, "A run is live: stop it and quit? (y/n)");
    else
        put(ml, 0, t->msg_err ? (tui_pair(t, CP_ERR) | A_BOLD) : A_NORMAL, "%s", t->msg);
    draw_footer(t);
    if (t->help)
        draw_help(t);
    if (t->editing) {
        curs_set(1);
        move(ml, 1 + (int)t->len < COLS ? 1 + (int)t->len : COLS - 1);
    } else if (t->prompt == PR_SAVE) {
        int x = 16 + (int)t->plen;
        curs_set(1);
        move(ml, x < COLS ? x : COLS - 1);
    } else if (t->pk.mode && !t->help) {
        int x = 2 + (int)t->pk.len;
        curs_set(1);
        move(LINES - 3, x < COLS ? x : COLS - 1);
    } else {
        curs_set(0);
    }
    wnoutrefresh(stdscr);
}
