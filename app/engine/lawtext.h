/*
 * lawtext.h -- the control-law text format: a law written by a person, read, checked and
 * packed as a `.law` file by `sarec law pack` (sarec-files(5), CONTROL-LAW TEXT).
 *
 * Lines; blank lines and lines whose first non-blank character is '#' are comments.
 * Header lines first, `KEYWORD VALUE`, in any order:
 *     name designer function configuration design_mach design_q_psf version
 *     release_date standard        one word each, required, once
 *     poc TEXT                      required, the rest of the line
 *     notes TEXT                    optional, repeatable (one line of notes each)
 *     states NAME... | states N     optional (none: a pure gain law), names repeatable
 *     sensor NAME UNIT SIGN [DESCRIPTION]     repeatable: the columns of B and D
 *     control NAME UNIT SIGN [DESCRIPTION]    repeatable: the rows of C and D
 * then blocks: a line `A`, `B`, `C` or `D` alone, followed by its rows of
 * whitespace-separated decimal numbers (a '#' ends a row early).  A, B, C are required
 * when there are states, D always; sizes n x n, n x ny, nu x n, nu x ny.
 *
 * lawtext_read checks everything it can without packing: keys, the naming convention
 * (sarec_lawname.h), every channel against the standard the law names (law_map_channel),
 * sizes and finite values; messages are "FILE:LINE: problem" (or "FILE: no 'poc' line").
 * Ownership: lawtext_read allocates *out, lawtext_free releases; lawtext_pack allocates
 * *buf (free()).
 */
#ifndef SAREC_LAWTEXT_H
#define SAREC_LAWTEXT_H

#include <stddef.h>

typedef struct lawtext lawtext;

/* Read and check the text file at path into a new *out. */
int lawtext_read(lawtext **out, const char *path, char *err, size_t errlen);

/* The law's name (the `name` line). */
const char *lawtext_name(const lawtext *t);

/* The law as one `.law` MessagePack map in a new buffer *buf of *len bytes; matrices as
 * arrays of float64, or with binary as bins of little-endian float64.  No timestamp is
 * written, so the same text always gives the same bytes. */
int lawtext_pack(const lawtext *t, int binary, void **buf, size_t *len, char *err,
                 size_t errlen);

/* Release t (NULL is fine). */
void lawtext_free(lawtext *t);

#endif
