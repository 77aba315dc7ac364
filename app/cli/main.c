/* main.c -- the sarec command: dispatch to a subcommand. */
#include <stdio.h>
#include <string.h>

#include "cmd.h"
#include "tui.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: sarec [<command> [options]]\n"
            "\n"
            "Without a command: the terminal interface (as 'sarec tui').\n"
            "\n"
            "commands:\n"
            "  tui        the terminal interface; takes the options of 'sarec run'\n"
            "  run        run a simulation headless and record it to HDF5\n"
            "  info       describe a plant set, plugin or run record\n"
            "  law        pack a control law from text (.law), show one\n"
            "  flutter    open-loop flutter and divergence boundaries of a plant set\n"
            "  rootlocus  eigenvalues of a plant set over q at one Mach, modes tracked\n"
            "  psd        Welch power spectral densities of recorded channels\n"
            "  frf        frequency response (H1, H2, coherence) from a record\n"
            "  rms        mean, RMS, min, max per channel; surface activity\n"
            "  stability  closed-loop eigenvalues and margins of a plant set with a law\n"
            "  sigma      singular values of the return difference I + L over frequency\n"
            "  batch      many runs from a plan file, in parallel, resumable, sharded\n"
            "  which      the file a plant-set or law name stands for\n"
            "\n"
            "`sarec <command> --help` describes each; see sarec(1).\n");
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return tui_main(0, NULL);
    const char *c = argv[1];
    if (!strcmp(c, "--help") || !strcmp(c, "-h") || !strcmp(c, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(c, "--version")) {
        printf("sarec %s\n", SAREC_VERSION);
        return 0;
    }
    if (!strcmp(c, "tui"))
        return tui_main(argc - 1, argv + 1);
    if (!strcmp(c, "run"))
        return cmd_run(argc - 1, argv + 1);
    if (!strcmp(c, "info"))
        return cmd_info(argc - 1, argv + 1);
    if (!strcmp(c, "law"))
        return cmd_law(argc - 1, argv + 1);
    if (!strcmp(c, "flutter"))
        return cmd_flutter(argc - 1, argv + 1);
    if (!strcmp(c, "rootlocus"))
        return cmd_rootlocus(argc - 1, argv + 1);
    if (!strcmp(c, "psd"))
        return cmd_psd(argc - 1, argv + 1);
    if (!strcmp(c, "frf"))
        return cmd_frf(argc - 1, argv + 1);
    if (!strcmp(c, "rms"))
        return cmd_rms(argc - 1, argv + 1);
    if (!strcmp(c, "stability"))
        return cmd_stability(argc - 1, argv + 1);
    if (!strcmp(c, "sigma"))
        return cmd_sigma(argc - 1, argv + 1);
    if (!strcmp(c, "batch"))
        return cmd_batch(argc - 1, argv + 1);
    if (!strcmp(c, "which"))
        return cmd_which(argc - 1, argv + 1);
    fprintf(stderr, "sarec: unknown command '%s'\n", c);
    usage(stderr);
    return 2;
}
