/* console.c -- the TUI's shared state helpers: the message line, line editing, `:` run
 * options and the scopes' channels.  The main loop (tui.c), the picker and the views use
 * them; they call none of those (ARCHITECTURE.md: no cycles). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sarec_engine.h"
#include "tui_int.h"

/* The message line. */
void tui_say(tui *t, int is_err, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->msg, sizeof t->msg, fmt, ap);
    va_end(ap);
    t->msg_err = is_err;
}

/* Point scope i at channel idx of the current engine. */
void tui_scope_set(tui *t, int i, int idx)
{
    const engine *e = t->s.eng;
    sc_reset(&t->sc[i], idx, eng_channel_name(e, idx), eng_channel_unit(e, idx),
             eng_channel_group(e, idx));
}

/* The first channel of group (after channel from), or -1. */
int tui_find_group(const engine *e, const char *group, int from)
{
    for (int i = from + 1; i < eng_channel_count(e); i++)
        if (!strcmp(eng_channel_group(e, i), group))
            return i;
    return -1;
}

/* Re-resolve the scopes on a new engine by name; defaults: an accelerometer, a strain
 * gauge (if any), a surface command and its position. */
void tui_scopes_attach(tui *t)
{
    const engine *e = t->s.eng;
    if (!e)
        return;
    eng_info in;
    eng_get_info(e, &in);
    for (int i = 0; i < TUI_MAX_SCOPES; i++)
        if (t->sc[i].rate_hz != in.rate_hz) {
            double w = t->sc[i].window_s;
            sc_free(&t->sc[i]);
            sc_init(&t->sc[i], in.rate_hz, NULL, 0);
            t->sc[i].window_s = w;
            t->sc[i].chan = -1;
        }
    const char *want[] = {"ACCEL", "CMD", "POS", "STRAIN"};
    for (int i = 0; i < TUI_MAX_SCOPES; i++) {
        int idx = t->sc[i].chan >= 0 ? eng_channel_index(e, t->sc[i].name) : -1;
        if (idx < 0)
            idx = tui_find_group(e, want[i], -1);
        if (idx < 0)
            idx = i < eng_channel_count(e) ? i : 0;
        double sc = t->sc[i].scale;
        tui_scope_set(t, i, idx);
        t->sc[i].scale = sc;
    }
}

/* A `:` run option applied through the same parser as `sarec run`. */
int tui_apply_opts(tui *t, const char *line)
{
    char err[UTIL_ERRLEN];
    if (ss_apply_line(&t->s, line, err, sizeof err)) {
        tui_say(t, 1, "%s", err);
        return -1;
    }
    if (t->s.conf_pending)
        tui_say(t, 0, "accepted; applies at the next start");
    else {
        tui_scopes_attach(t);
        tui_say(t, 0, "accepted");
    }
    return 0;
}

/* ---- keys */

int tui_edit_key(char *buf, size_t *len, size_t cap, int ch)
{
    if (ch == 27)
        return -1;
    if (ch == '\n' || ch == '\r' || ch == KEY_ENTER)
        return 1;
    if (ch == KEY_BACKSPACE || ch == 127 || ch == 8) {
        if (!*len)
            return -1;
        buf[--*len] = 0;
    } else if (ch == 21) { /* ^U */
        *len = 0;
        buf[0] = 0;
    } else if (ch >= 32 && ch < 256 && *len + 1 < cap) {
        buf[(*len)++] = (char)ch;
        buf[*len] = 0;
    }
    return 0;
}
