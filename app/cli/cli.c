/* cli.c -- what every subcommand shares: CSV fields, the option loop's messages. */
#include "cli.h"

#include <string.h>

void cli_csv_field(FILE *f, const char *s, int sep)
{
    if (!s)
        s = "";
    if (strpbrk(s, ",\"\n\r")) {
        fputc('"', f);
        for (; *s; s++) {
            if (*s == '"')
                fputc('"', f);
            fputc(*s, f);
        }
        fputc('"', f);
    } else {
        fputs(s, f);
    }
    fputc(sep, f);
}
