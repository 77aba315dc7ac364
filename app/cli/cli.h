/*
 * cli.h -- helpers shared by the sarec subcommands (app/cli/cmd_*.c): one way to print a
 * CSV field and one way to refuse an option.  Nothing here allocates.
 */
#ifndef SAREC_CLI_H
#define SAREC_CLI_H

#include <stdio.h>

/* Print one CSV field (RFC 4180 quoting) followed by sep (',' or '\n'). */
void cli_csv_field(FILE *f, const char *s, int sep);

#endif
