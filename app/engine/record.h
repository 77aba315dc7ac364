/*
 * record.h -- the HDF5 run record: one file per run, written as the run goes.
 *
 * Layout (documented in sarec-files(5)); HDF5 1.10 file format:
 *   /                      attrs: format="sarec-record", format_version=2 (int),
 *                                 status ("running" | "completed" | "interrupted: SIGTERM" |
 *                                 "failed: <reason>"), n_samples (int64; 0 until close),
 *                                 rate_hz (double), sarec_version, created (ISO 8601 UTC)
 *   /time                  float64 [N], seconds from run start, t_k = k / rate_hz
 *   /channels/<NAME>       float64 [N], attrs units, sign, description, group (strings)
 *   /config                group; one attribute per configuration key (string or double)
 *   /events                compound [M] {t float64, name S64, old S128, new S128}
 * Datasets are chunked and extendible.  At the first sample or event the file switches to
 * SWMR writing, so that other processes can read it while it grows; data is appended
 * block by block and the file is flushed (H5Fflush) at least once per second of wall-clock
 * time, so a crash loses at most the last second (the file then keeps its SWMR-write mark:
 * it opens as a SWMR reader).  Attributes set after the switch (HDF5 forbids changing
 * them in SWMR mode) are kept in memory and written, with the final status and
 * n_samples, by rec_close, which closes the file and reopens it.  Ownership: the writer
 * copies everything it is given.
 *
 * Failure: every function returns 0 or -1 with a one-line message in err naming the
 * file.  After a failed append the writer stays closable and close() still leaves a
 * readable file with the data written so far and status "failed: ...".
 */
#ifndef SAREC_RECORD_H
#define SAREC_RECORD_H

#include <stddef.h>

typedef struct rec_channel {
    const char *name, *unit, *sign, *description, *group;
} rec_channel;

typedef struct rec_writer rec_writer;

/* Create the record at path with nch channels sampled at rate_hz.  Refuses an existing
 * file unless force is set (then replaces it).  On failure nothing is left at path. */
int rec_open(rec_writer **out, const char *path, int force, const rec_channel *ch,
             size_t nch, double rate_hz, char *err, size_t errlen);

/* Configuration entries, stored as attributes of /config.  Any time before close (after
 * the first sample or event they reach the file only at close). */
int rec_config_str(rec_writer *w, const char *key, const char *val, char *err, size_t errlen);
int rec_config_num(rec_writer *w, const char *key, double val, char *err, size_t errlen);

/* Further attributes of the root group (e.g. outcome, diverged_at_s), replacing a key
 * written before.  Any time before close (as rec_config_*). */
int rec_root_str(rec_writer *w, const char *key, const char *val, char *err, size_t errlen);
int rec_root_num(rec_writer *w, const char *key, double val, char *err, size_t errlen);

/* Append k samples.  data is channel-major: data[c * stride + i] is sample i of channel c,
 * for c < nch, i < k (stride >= k).  Time is implied by the sample count.  Flushes to disk
 * when more than a second of wall-clock time has passed since the last flush. */
int rec_append(rec_writer *w, const double *data, size_t k, size_t stride, char *err,
               size_t errlen);

/* Append one event (t in s of simulated time; name cut to 63 bytes, old and new to 127). */
int rec_event(rec_writer *w, double t, const char *name, const char *old_val,
              const char *new_val, char *err, size_t errlen);

/* Flush everything written so far to disk now. */
int rec_flush(rec_writer *w, char *err, size_t errlen);

/* Write the final status, n_samples and the attributes kept since the switch to SWMR
 * (closing the file and reopening it), close and free w (also when w had failed).
 * status: "completed", "interrupted: SIGTERM", "failed: ...". */
int rec_close(rec_writer *w, const char *status, char *err, size_t errlen);

/* Number of samples appended so far. */
size_t rec_samples(const rec_writer *w);

/* ---- reading (for `sarec info` and the analyses) */

/* Print a readable summary of a record at path (attributes, config, channels with units
 * and signs, events) to stdout; as CSV tables if csv.  Returns 0 or -1. */
int rec_info(const char *path, int csv, char *err, size_t errlen);

/* 1 if path starts with the HDF5 signature, else 0. */
int rec_is_hdf5(const char *path);

#endif
